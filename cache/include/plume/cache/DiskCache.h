// SPDX-License-Identifier: MIT
// Baked steps on disk: one Blosc-compressed .vdb file per product per step, keyed by the source
// identity, the step and only the parameters that product depends on. Every entry carries the
// envelope of BinaryEntry.h (lengths and checksums of every byte, checked before OpenVDB parses
// it) and is published atomically, so a reader sees a whole, verified file or none, and two
// processes (or machines) baking the same step leave one valid file. A damaged, stale, foreign
// or old-format file is reported and treated as absent (the caller rebakes and replaces it).
// The index (per-step maxima) is derived from the entries themselves: nothing else is written
// per step, and no lock is held across processes. docs/RELIABILITY.md has the guarantees.
#pragma once
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plume/cache/BakedStep.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Extent.h"

namespace plume::cache {

enum class Product { Density, Gradient };
const char* productName(Product p) noexcept;

/// What the cache knows about a (source, parameters) pair across steps: the normalisation
/// reference comes from here.
struct BakeIndex {
    std::size_t stepCount = 0;                 ///< steps in the source
    std::map<std::size_t, double> maxDensity;  ///< per baked step
    /// The maximum over all steps, once every step has been baked (or scanned).
    std::optional<double> allStepsMax() const;
    /// The maximum over the steps baked so far (0 when none).
    double seenMax() const;
};

/// One source in the cache, for `plume cache --list`.
struct CacheSourceSummary {
    std::filesystem::path folder;    ///< root/src-<hash>
    std::string path;                ///< the source as recorded ("(unknown)" without a record)
    std::vector<std::string> paths;  ///< every path it was used at (the first is `path`)
    std::string layout;
    bool orphaned = false;  ///< its files changed or are gone: nothing here is served
    std::string orphanReason;
    std::size_t parameterSets = 0;                ///< kde-* folders (radius, voxel, frame)
    std::size_t steps = 0;                        ///< distinct steps with any entry
    std::map<std::string, std::size_t> products;  ///< "density" -> entries, ...
    std::uintmax_t bytes = 0;
    std::chrono::system_clock::time_point lastUsed{};
};

struct CachePruneOptions {
    bool orphaned = false;                          ///< sources whose files changed or are gone
    std::optional<std::chrono::seconds> olderThan;  ///< sources unused for longer
    std::optional<std::uintmax_t> maxBytes;  ///< least recently used sources first, until under
    std::optional<std::string> source;       ///< every entry of this source path
    bool dryRun = false;
};

struct CachePruneReport {
    std::vector<CacheSourceSummary> removed;
    std::uintmax_t bytesFreed = 0;
    std::size_t temporaries = 0;  ///< left by killed writers
    std::size_t legacy = 0;       ///< index.json / index.lock of older versions
};

class DiskCache {
  public:
    /// `root` is created when the first entry is stored.
    explicit DiskCache(std::filesystem::path root);
    ~DiskCache();
    /// $XDG_CACHE_HOME/plume, else ~/.cache/plume.
    static std::filesystem::path defaultRoot();

    const std::filesystem::path& root() const noexcept { return mRoot; }
    /// The folder holding every entry of (source, params).
    std::filesystem::path folder(const ingest::SourceIdentity& source,
                                 const DensityParams& params) const;
    std::filesystem::path entryPath(const ingest::SourceIdentity& source,
                                    const DensityParams& params, std::size_t step,
                                    Product product) const;
    bool contains(const ingest::SourceIdentity& source, const DensityParams& params,
                  std::size_t step, Product product) const;

    /// Loads the density (and the gradient when `gradient`) of `step`. Returns nothing when an
    /// entry is missing; a file that fails its envelope, its key or its parse adds a warning
    /// naming it and returns nothing too.
    std::optional<BakedStep> load(const ingest::SourceIdentity& source, const DensityParams& params,
                                  std::size_t step, bool gradient,
                                  std::vector<std::string>* warnings = nullptr) const;
    /// The compact playback entry of `step` (its density as bricks of `format`).
    std::filesystem::path bricksPath(const ingest::SourceIdentity& source,
                                     const DensityParams& params, std::size_t step,
                                     TexelFormat format) const;
    /// Loads the step's bricks (BakedStep::bricks, with its metadata): nothing when absent; a
    /// file that fails its envelope, its key or its parse adds a warning naming it.
    std::optional<BakedStep> loadBricks(const ingest::SourceIdentity& source,
                                        const DensityParams& params, std::size_t step,
                                        TexelFormat format,
                                        std::vector<std::string>* warnings = nullptr) const;
    /// Writes the step's bricks; returns the bytes written. Throws like store().
    std::size_t storeBricks(const ingest::SourceIdentity& source, const DensityParams& params,
                            std::size_t stepCount, const BakedStep& step);

    /// Writes the step's density (unless `writeDensity` is false: asking for a gradient later
    /// never rewrites a valid density) and its gradient when it holds one. Returns the bytes
    /// written. Throws CacheWriteError (a plume::Error) naming the file and the OS's reason; no
    /// partial file is left.
    std::size_t store(const ingest::SourceIdentity& source, const DensityParams& params,
                      std::size_t stepCount, const BakedStep& step, bool writeDensity = true);

    /// The robust extent of `step` recorded for `source` (the plan's first step: a sequence in
    /// the cache plans without reading it again), or nothing when absent or unusable.
    std::optional<ingest::Extent> loadExtent(const ingest::SourceIdentity& source,
                                             std::size_t step) const;
    /// Records it (a small checksummed entry beside the source record); returns its bytes.
    /// Throws CacheWriteError like store().
    std::size_t storeExtent(const ingest::SourceIdentity& source, std::size_t step,
                            const ingest::Extent& extent);

    /// One slab's blocks of a step whose slabs were baked by several processes (the cluster
    /// bake: tile `k` of `of`), kept in the folder's tiles/ until the step is merged; an entry
    /// with the envelope like every other. storeTile returns its bytes and throws like store();
    /// loadTile throws plume::Error naming the file when it is missing, damaged or another's;
    /// removeTiles removes every tile of `step` (after its merge, or before it is cut anew).
    std::filesystem::path tilePath(const ingest::SourceIdentity& source,
                                   const DensityParams& params, std::size_t step, std::size_t k,
                                   std::size_t of) const;
    std::size_t storeTile(const ingest::SourceIdentity& source, const DensityParams& params,
                          std::size_t step, std::size_t k, std::size_t of,
                          const kernels::KdeBlocks& blocks);
    kernels::KdeBlocks loadTile(const ingest::SourceIdentity& source, const DensityParams& params,
                                std::size_t step, std::size_t k, std::size_t of) const;
    void removeTiles(const ingest::SourceIdentity& source, const DensityParams& params,
                     std::size_t step) const;

    /// Runs a write of the cache (returns its bytes). The first failure is said once in
    /// `warnings` and turns further writes of this DiskCache off: the caller goes on from
    /// memory. Returns 0 for a failed or skipped write. Thread-safe.
    std::size_t guardWrite(const std::function<std::size_t()>& write,
                           std::vector<std::string>* warnings) const;
    /// Whether a write failed (and writes are off).
    bool writesFailed() const noexcept;

    /// The per-step maxima of (source, params), read from the envelopes of the density entries
    /// of either form.
    BakeIndex index(const ingest::SourceIdentity& source, const DensityParams& params) const;
    /// The meta record of an entry of another product (AO, arrows) of `step`.
    std::string entryMeta(const ingest::SourceIdentity& source, const DensityParams& params,
                          std::size_t step, const std::string& product) const;

    /// Every source in the cache, newest use first.
    std::vector<CacheSourceSummary> list() const;
    /// Removes what `options` selects, and every stale temporary and legacy file.
    CachePruneReport prune(const CachePruneOptions& options);

  private:
    struct State;
    std::filesystem::path mRoot;
    std::unique_ptr<State> mState;
    /// Once per folder and process: stale temporaries removed, the source record written or
    /// marked as used.
    void openFolder(const ingest::SourceIdentity& source, const std::filesystem::path& folder,
                    bool writing) const;
};

}  // namespace plume::cache
