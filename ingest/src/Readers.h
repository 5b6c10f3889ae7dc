// SPDX-License-Identifier: MIT
// Private to ingest: the layout adapters and how Dataset finds them.
#pragma once
#include <algorithm>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "H5.h"
#include "Series.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Reader.h"

namespace plume::ingest {

/// Rows per chunk when streaming positions: small enough that a chunk read from the file is
/// still in cache when it is converted to offsets (64 Ki rows: 768 KiB of float32 x, y, z,
/// 1.5 MiB of double), large enough that HDF5's cost per call stays small. The origin is
/// chosen from the first chunk (StepAssembler).
inline constexpr std::size_t kChunkRows = std::size_t(1) << 16;
/// More steps than any real series has: a damaged header claiming more is refused before
/// anything is allocated per step.
inline constexpr std::size_t kMaxSteps = std::size_t(1) << 24;

/// Streams `count` rows to `out` in chunks; `read(first, n, x, y, z)` fills three arrays
/// of T (double, or float for float32 sources: no conversion inside HDF5).
template <class T>
void streamPositions(std::size_t count, StepAssembler& out,
                     const std::function<void(std::size_t, std::size_t, T*, T*, T*)>& read);

/// Streams `count` interleaved rows of `dim` values (2 or 3) to `out` in chunks;
/// `read(first, n, rows)` fills n * dim values of T.
template <class T>
void streamPositionRows(std::size_t count, std::size_t dim, StepAssembler& out,
                        const std::function<void(std::size_t, std::size_t, T*)>& read);

/// The order of n ids (one vectorised pass; StepAssembler.cpp).
StepAssembler::IdOrder idOrder(const std::int64_t* ids, std::size_t n);
/// Extends `all` (the order of the rows before) by `next` (`first`: there were none).
void joinIdOrder(StepAssembler::IdOrder& all, const StepAssembler::IdOrder& next,
                 std::int64_t lastBefore, std::int64_t firstOfNext, bool first);

/// Reads `count` ids into `out` in chunks of kChunkRows, `read(first, n, out + first)`
/// returning how many were NaN/Inf (h5::readIds), noting their order while each chunk is in
/// cache. Returns the NaN/Inf count; hand both to StepAssembler::ids.
template <class Read>
std::size_t readIdChunks(std::size_t count, std::int64_t* out, StepAssembler::IdOrder& order,
                         const Read& read) {
    std::size_t nonFinite = 0;
    for (std::size_t first = 0; first < count; first += kChunkRows) {
        const std::size_t n = std::min(kChunkRows, count - first);
        nonFinite += read(first, n, out + first);
        joinIdOrder(order, idOrder(out + first, n), first ? out[first - 1] : 0, out[first],
                    first == 0);
    }
    return nonFinite;
}

/// Splits `n` interleaved rows of `dim` (2 or 3) values into x, y, z; z = 0 when dim is 2.
template <class T>
void splitRows(const T* rows, std::size_t n, std::size_t dim, T* x, T* y, T* z) {
    if (dim == 3) {  // the common case, without a branch per row
        for (std::size_t i = 0; i < n; ++i)
            x[i] = rows[3 * i], y[i] = rows[3 * i + 1], z[i] = rows[3 * i + 2];
        return;
    }
    for (std::size_t i = 0; i < n; ++i) x[i] = rows[2 * i], y[i] = rows[2 * i + 1], z[i] = T(0);
}

/// The attributes of `available` (one step's) that `request` asks for. Throws naming
/// `object` for a name the step does not have, listing what it has.
std::vector<const AttributeInfo*> requestedAttributes(const std::vector<AttributeInfo>& available,
                                                      const ReadRequest& request,
                                                      const h5::Where& where,
                                                      const std::string& object);
/// A scan failure as StepInfo::problem: the reason, prefixed by the object unless that is the
/// step's own location.
std::string problemText(const IngestError& e, const std::string& location);
/// Adds `a` to `all` unless an attribute of that name is already there.
void addAttribute(std::vector<AttributeInfo>& all, const AttributeInfo& a);

/// A detectable layout: `probe` looks at an open file's structure, cheaply.
struct LayoutEntry {
    const char* name;
    const char* lookedFor;  ///< shown when nothing matches
    bool series;            ///< its steps may be files of their own (a folder or glob opens it)
    std::function<bool(hid_t file)> probe;
    /// `file` is `path` opened; for a folder or a glob, `path` is the candidate that probed.
    std::function<std::unique_ptr<Reader>(h5::Handle file, const std::string& path,
                                          const series::Input& input, const OpenOptions& options)>
        open;
};

/// All detectable layouts, in probing order.
const std::vector<LayoutEntry>& detectableLayouts();

bool probeH5Part(hid_t file);
std::unique_ptr<Reader> openH5Part(h5::Handle file, const std::string& path,
                                   const OpenOptions& options);
bool probeOpenPmd(hid_t file);
std::unique_ptr<Reader> openOpenPmd(h5::Handle file, const std::string& path,
                                    const series::Input& input, const OpenOptions& options);
bool probeH5md(hid_t file);
std::unique_ptr<Reader> openH5md(h5::Handle file, const std::string& path,
                                 const OpenOptions& options);
bool probePartType(hid_t file);
std::unique_ptr<Reader> openPartType(h5::Handle file, const std::string& path,
                                     const series::Input& input, const OpenOptions& options);
std::unique_ptr<Reader> openPlain(h5::Handle file, const std::string& path,
                                  const PlainLayout& layout);

}  // namespace plume::ingest
