// SPDX-License-Identifier: MIT
// Baked steps on disk: one Blosc-compressed .vdb file per product per step, keyed by the source
// identity, the step and only the parameters that product depends on. Entries are written to
// a temporary name, fsynced and renamed, so a reader sees a whole file or none, and two
// processes baking the same step leave one valid file. A damaged, stale or foreign file is
// reported and treated as absent (the caller rebakes and the new file replaces it).
#pragma once
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "plume/cache/BakedStep.h"
#include "plume/ingest/Dataset.h"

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

class DiskCache {
public:
    /// `root` is created when the first entry is stored.
    explicit DiskCache(std::filesystem::path root);
    /// $XDG_CACHE_HOME/plume, else ~/.cache/plume.
    static std::filesystem::path defaultRoot();

    const std::filesystem::path& root() const noexcept { return mRoot; }
    /// The folder holding every entry of (source, params).
    std::filesystem::path folder(const ingest::SourceIdentity& source, const DensityParams& params) const;
    std::filesystem::path entryPath(const ingest::SourceIdentity& source, const DensityParams& params,
                                    std::size_t step, Product product) const;
    bool contains(const ingest::SourceIdentity& source, const DensityParams& params,
                  std::size_t step, Product product) const;

    /// Loads the density (and the gradient when `gradient`) of `step`. Returns nothing when an
    /// entry is missing; a file that fails to read, checksum or match its key adds a warning
    /// naming it and returns nothing too.
    std::optional<BakedStep> load(const ingest::SourceIdentity& source, const DensityParams& params,
                                  std::size_t step, bool gradient,
                                  std::vector<std::string>* warnings = nullptr) const;
    /// Writes the step's density (unless `writeDensity` is false: asking for a gradient later
    /// never rewrites a valid density) and its gradient when it holds one. Returns the bytes
    /// written. Updates the index. Throws plume::Error naming the file on an I/O failure (no partial file is left).
    std::size_t store(const ingest::SourceIdentity& source, const DensityParams& params,
                      std::size_t stepCount, const BakedStep& step, bool writeDensity = true);

    BakeIndex index(const ingest::SourceIdentity& source, const DensityParams& params) const;
    /// Records a step's maximum in the index (store() does this itself).
    void noteMax(const ingest::SourceIdentity& source, const DensityParams& params,
                 std::size_t stepCount, std::size_t step, double maxDensity);

private:
    std::filesystem::path mRoot;
};

}  // namespace plume::cache
