// SPDX-License-Identifier: MIT
// Trajectory arrows as a cached product: pathlines over a window of steps matched by particle
// id, clustered (kernels/Pathlines.h), kept per (source, frame, step, window, thresholds) in
// memory and in the disk cache's folder beside the .vdb files. Nothing here runs unless a scene
// turns arrows on.
#pragma once
#include <atomic>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "plume/cache/BakedStep.h"
#include "plume/cache/DiskCache.h"
#include "plume/cache/TrajectoryArrows.h"
#include "plume/ingest/BakePlan.h"
#include "plume/ingest/Dataset.h"
#include "plume/kernels/Pathlines.h"

namespace plume::cache {

/// Pathlines through `steps` (oldest first; the last is the current step), in the current
/// step's particle order, matched by `ParticleStep::ids` (the file's ids, or the row index
/// where the layout has none), positions relative to `frameOrigin`. A current particle absent
/// from a step of the window is skipped and counted in `missing`. Throws plume::Error naming
/// the step and the count when a step repeats an id (ids would match the wrong particles).
kernels::Pathlines matchPathlines(const std::vector<const ingest::ParticleStep*>& steps,
                                  const std::array<double, 3>& frameOrigin,
                                  std::size_t* missing = nullptr);

/// Clusters `pathlines` and keeps each kept cluster's reference as an arrow.
TrajectoryArrows arrowsFromPathlines(const kernels::Pathlines& pathlines, const ArrowParams& params,
                                     std::size_t missing = 0);

/// A step's arrows on demand: from the disk cache when a valid entry is there, else the window's
/// steps are read, matched and clustered, and the result stored. Thread-safe except that
/// compute() reads the dataset (callers serialise it with their other reads).
class ArrowBaker {
  public:
    /// `disk` may be null (nothing stored). Throws plume::Error for a window below 2 or NaN values.
    ArrowBaker(const ingest::Dataset& dataset, const ingest::BakePlan& plan, ArrowParams params,
               DiskCache* disk);

    const ArrowParams& params() const noexcept { return mParams; }
    /// 16 hex digits over the parameters: what names its entries besides the step.
    std::string key() const;
    /// The disk entry of step `i`.
    std::filesystem::path entryPath(std::size_t i) const;
    /// Step `i`'s arrows from disk, or nothing (a damaged or foreign file adds a warning).
    std::optional<TrajectoryArrows> load(std::size_t i,
                                         std::vector<std::string>* warnings = nullptr) const;
    /// Reads the window ending at step `i` and clusters it (nothing stored). Not for two threads
    /// at once (it recycles the window's buffers). Throws IngestError / plume::Error.
    TrajectoryArrows cluster(std::size_t i, std::vector<std::string>* warnings = nullptr);
    /// Writes step `i`'s arrows to the disk cache (nothing without one); returns the bytes.
    /// Throws CacheWriteError / plume::Error naming the file.
    std::size_t store(std::size_t i, const TrajectoryArrows& arrows) const;
    /// cluster(), then store() under the disk cache's write guard.
    TrajectoryArrows compute(std::size_t i, std::vector<std::string>* warnings = nullptr);
    /// load(), else compute().
    TrajectoryArrows get(std::size_t i, std::vector<std::string>* warnings = nullptr);

    /// Work done, for the tests that check that only what a scene asks for is computed.
    std::size_t computed() const noexcept { return mComputed.load(); }
    std::size_t loaded() const noexcept { return mLoaded.load(); }
    double lastSeconds() const noexcept { return mLastSeconds.load(); }

  private:
    const ingest::Dataset& mDataset;
    std::array<double, 3> mFrameOrigin;
    DensityParams mDensityParams;
    ArrowParams mParams;
    DiskCache* mDisk;
    std::vector<ingest::ParticleStep> mSteps;  // the window's buffers, recycled
    std::atomic<std::size_t> mComputed{0};
    mutable std::atomic<std::size_t> mLoaded{0};
    std::atomic<double> mLastSeconds{0};
};

/// Writes / reads the small binary entry (magic, version, key, checksum). Throws plume::Error
/// naming the file (read: also for a wrong key or a damaged file).
/// writeArrows returns the bytes written.
std::size_t writeArrows(const std::filesystem::path& path, const TrajectoryArrows& arrows,
                        std::uint64_t key);
TrajectoryArrows readArrows(const std::filesystem::path& path, std::uint64_t key);

}  // namespace plume::cache
