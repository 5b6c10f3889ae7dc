// SPDX-License-Identifier: MIT
// A baked step on demand: from the disk cache when it holds a valid entry, else read, baked and
// stored. Only what was asked for is computed: no gradient unless asked, and a gradient asked
// for later is added without rewriting the density.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "plume/cache/BakedStep.h"
#include "plume/cache/DiskCache.h"
#include "plume/ingest/BakePlan.h"
#include "plume/ingest/Dataset.h"
#include "plume/kernels/Bake.h"

namespace plume::cache {

struct StepBakerOptions {
    bool gradient = false;
    kernels::Backend backend = kernels::Backend::Auto;
    bool force = false;  ///< rebake even when the disk cache holds the step
};

struct StepOutcome {
    BakedStep step;
    bool fromDisk = false;
    kernels::Backend backend = kernels::Backend::Tbb;  ///< when baked
    std::string device;
    double readSeconds = 0, bakeSeconds = 0, writeSeconds = 0, loadSeconds = 0;
    std::size_t bytesWritten = 0;
    std::size_t particles = 0;    ///< baked (after NaN/Inf and unplaceable drops)
    std::size_t dropped = 0;      ///< NaN/Inf rows and unplaceable particles
    std::vector<std::string> warnings;
};

class StepBaker {
public:
    /// `disk` may be null (bake only, nothing stored). The dataset must outlive the baker.
    StepBaker(const ingest::Dataset& dataset, ingest::BakePlan plan, StepBakerOptions options,
              DiskCache* disk);

    /// Step `i` (throws plume::Error / IngestError naming the step when it cannot be read).
    StepOutcome get(std::size_t i);

    const ingest::BakePlan& plan() const noexcept { return mPlan; }
    DensityParams params() const noexcept;

private:
    const ingest::Dataset& mDataset;
    ingest::BakePlan mPlan;
    StepBakerOptions mOptions;
    DiskCache* mDisk;
    ingest::ParticleStep mStep;  // recycled between steps: no fresh pages per step
    std::vector<float> mXyz;
};

}  // namespace plume::cache
