// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "plume/ingest/ParticleStep.h"
#include "plume/ingest/Types.h"

namespace plume::ingest {

/// What to read of a step besides positions.
struct ReadRequest {
    bool ids = true;                      ///< read the id dataset when the layout has one
    bool allAttributes = false;           ///< every attribute of the step
    std::vector<std::string> attributes;  ///< else just these (unknown names are an error)
    /// Every stride-th row only (rows 0, s, 2s, ...): a subsample spread over the whole step,
    /// not its first rows (files are often sorted in space). Ids and attributes are of the same
    /// rows; row-index ids stay the file's row numbers. 1: every row.
    std::size_t stride = 1;
};

/// Where a streamed step's positions go, one chunk at a time (StepAssembler's streaming mode,
/// Dataset::streamStep): the chunk's kept rows as float offsets from `origin` (the step's
/// origin, the same for every chunk), in row order.
using StepChunkSink = std::function<void(const glm::dvec3& origin, std::span<const float> offsets)>;

/// Receives one step's data from a Reader and assembles the ParticleStep: drops particles
/// with a NaN/Inf coordinate (compacting ids and attributes to match), picks the origin and
/// converts positions to float offsets. Readers feed positions in row order, in chunks, so
/// a step is never held twice in double precision. The buffers of `recycle` are reused:
/// on this machine fresh pages cost more than reading them from the page cache.
class StepAssembler {
  public:
    /// `count` rows are declared; `context` ("FILE: OBJECT") prefixes warnings.
    StepAssembler(std::size_t index, double time, std::size_t count, std::string context,
                  ParticleStep recycle = {});
    /// Streaming: each chunk of converted positions goes to `sink` (then its buffer is reused)
    /// instead of into the step, so memory is one chunk whatever the step's size. finish() then
    /// returns a step without offsets and ids (bounds, counts, warnings); keptRows() counts the
    /// positions the sink received. Ids and attributes must not be read in this mode.
    StepAssembler(std::size_t index, double time, std::size_t count, std::string context,
                  StepChunkSink sink);
    ~StepAssembler();
    StepAssembler(const StepAssembler&) = delete;
    StepAssembler& operator=(const StepAssembler&) = delete;

    /// Rows [first, first + n) of x, y, z in double. Chunks must arrive in order.
    void positions(std::size_t first, const double* x, const double* y, const double* z,
                   std::size_t n);
    /// Same for float32 sources, read without HDF5's type conversion.
    void positions(std::size_t first, const float* x, const float* y, const float* z,
                   std::size_t n);
    /// Rows [first, first + n) as stored by (N, dim) layouts: `dim` (2 or 3) interleaved values
    /// per row, z = 0 for 2-D. The same result as splitting them into x, y, z, without the
    /// split.
    void positionRows(std::size_t first, const double* rows, std::size_t dim, std::size_t n);
    void positionRows(std::size_t first, const float* rows, std::size_t dim, std::size_t n);
    /// A buffer of `count` ids to fill and hand back through ids() (recycled when possible).
    std::vector<std::int64_t> idBuffer();
    /// What a reader noted of the ids while each chunk of them was still in cache
    /// (readIdChunks): spares ids() a pass over all of them from memory.
    struct IdOrder {
        bool increasing = true, decreasing = true;  ///< strictly, over all rows
        std::int64_t lo = 0, hi = 0;
    };
    /// Ids of all `count` rows (before dropping); `nonFinite` of them were NaN/Inf floats
    /// (h5::readIds counts them). Counts repeated ids and warns about both, with counts.
    /// `order`, when given, must describe `rowIds` (no ids are dropped in between).
    void ids(std::vector<std::int64_t> rowIds, std::size_t nonFinite = 0,
             const IdOrder* order = nullptr);
    /// A buffer of `count * components` values for attribute `name` (recycled when possible).
    std::vector<float> attributeBuffer(const std::string& name, int components);
    /// All `count` rows of one attribute, `components` values per row.
    void attribute(std::string name, int components, std::vector<float> rowValues);
    void warn(std::string message);
    /// Finishes the step. Throws IngestError if fewer rows arrived than declared.
    ParticleStep finish();

    /// Rows read so far.
    std::size_t rowsSeen() const noexcept;
    /// Rows kept so far (read, less those dropped for a NaN/Inf position).
    std::size_t keptRows() const noexcept;

  private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// A layout adapter: how one file format maps onto steps of particles. Implementations
/// (H5Part, plain, and the next layouts) scan metadata when opened and read a step only in
/// readStep(). All functions are const and safe to call from one thread at a time.
class Reader {
  public:
    virtual ~Reader() = default;

    /// Layout name shown to users ("H5Part", "plain").
    virtual std::string layout() const = 0;
    virtual std::size_t stepCount() const = 0;
    /// Metadata of step `i` (< stepCount()).
    virtual const StepInfo& step(std::size_t i) const = 0;
    /// Attributes offered by at least one step, in the order found.
    virtual std::vector<AttributeInfo> attributes() const = 0;
    /// Whether every step carries particle ids.
    virtual bool hasIds() const = 0;
    /// Reads step `i` into `out`. Throws IngestError naming file, object and step.
    virtual void readStep(std::size_t i, const ReadRequest& request, StepAssembler& out) const = 0;
    /// Whether readStep reads `request`'s stride itself (a strided selection: only those rows
    /// are converted, and `out` is declared ceil(count / stride) rows). Otherwise Dataset reads
    /// every row and keeps every stride-th.
    virtual bool readsStrided(const ReadRequest&) const { return false; }
    /// The layout's own terms for `plume info` (species, units, file attributes...).
    virtual std::vector<std::pair<std::string, std::string>> properties() const { return {}; }
    /// Volume of the region the particles were seeded in, when the file records one.
    virtual std::optional<double> seedVolume() const { return std::nullopt; }
    /// Warnings found while scanning (merged, one line per kind).
    virtual std::vector<std::string> warnings() const { return {}; }
    /// A cheap fingerprint of the file's layout (dataset names, shapes, types) for cache keys.
    virtual std::string layoutSignature() const = 0;
    /// Every file the steps are read from (one for single-file layouts; each member of a
    /// series, in step order): what outputs must never overwrite and the cache key hashes.
    virtual std::vector<std::string> files() const = 0;
};

}  // namespace plume::ingest
