// SPDX-License-Identifier: MIT
// The streaming cache's source for a real dataset: the StepBaker's phases on the cache's
// threads. Disk cache loads (.vdb, Blosc) run on every I/O thread at once; HDF5 reads one at a
// time (Debian's HDF5 serialises every call under one lock, so more readers gain nothing);
// bakes one at a time on a compute thread (the TBB bake already uses every core, the OpenCL
// bake has one queue), each stored in the disk cache as it is baked.
#pragma once
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "plume/cache/StepBaker.h"
#include "plume/cache/StepCache.h"

namespace plume::cache {

class StepBakerSource final : public StepSource {
  public:
    /// Same arguments as StepBaker; the dataset (and `disk`, when given) must outlive the source.
    StepBakerSource(const ingest::Dataset& dataset, ingest::BakePlan plan, StepBakerOptions options,
                    DiskCache* disk);

    std::size_t stepCount() const override { return mStepCount; }
    Fetched fetch(std::size_t step, std::stop_token cancel) override;
    BakedStep bake(std::size_t step, Input& input, std::vector<std::string>& warnings,
                   std::stop_token cancel) override;
    void recycle(std::unique_ptr<Input> input) override;

    const StepBaker& baker() const noexcept { return mBaker; }
    /// Arrow computations (not disk loads) so far: zero unless a scene turned arrows on.
    std::size_t arrowComputations() const noexcept { return mBaker.arrowComputations(); }
    /// The device of the last bake ("" before the first).
    std::string lastDevice() const;

  private:
    struct BakerInput;
    std::unique_ptr<Input> takeInput();

    StepBaker mBaker;
    std::size_t mStepCount;
    std::mutex mReadMutex;  // StepBaker::read recycles one ParticleStep; HDF5 serialises anyway
    std::mutex mBakeMutex;  // one bake at a time
    mutable std::mutex mPoolMutex;
    std::vector<std::unique_ptr<Input>> mPool;
    std::string mLastDevice;
};

}  // namespace plume::cache
