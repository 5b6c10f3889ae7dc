// SPDX-License-Identifier: MIT
#include "plume/cache/StepBaker.h"

#include <chrono>

#include "plume/Error.h"

namespace plume::cache {

namespace {

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

StepBaker::StepBaker(const ingest::Dataset& dataset, ingest::BakePlan plan, StepBakerOptions options,
                     DiskCache* disk)
    : mDataset(dataset), mPlan(std::move(plan)), mOptions(options), mDisk(disk) {}

DensityParams StepBaker::params() const noexcept {
    return {mPlan.radius, mPlan.voxelSize, mPlan.frameOrigin};
}

StepOutcome StepBaker::get(std::size_t i) {
    using Clock = std::chrono::steady_clock;
    StepOutcome out;
    const auto source = mDataset.source();
    const DensityParams p = params();
    bool haveDensity = false;
    if (mDisk && !mOptions.force) {
        const auto t0 = Clock::now();
        if (auto hit = mDisk->load(source, p, i, mOptions.gradient, &out.warnings)) {
            out.step = std::move(*hit);
            out.fromDisk = true;
            out.loadSeconds = since(t0);
            out.particles = out.step.meta.particles;
            return out;
        }
        // The density alone may be there when the gradient is asked for later: keep it.
        haveDensity = mOptions.gradient && mDisk->load(source, p, i, false, nullptr).has_value();
    }

    auto t0 = Clock::now();
    mDataset.readStep(i, {}, mStep);
    ingest::bakeInput(mStep, mPlan, mXyz);
    out.readSeconds = since(t0);
    out.warnings.insert(out.warnings.end(), mStep.warnings.begin(), mStep.warnings.end());

    t0 = Clock::now();
    const kernels::KdeSettings settings{mPlan.radius, mPlan.voxelSize, mOptions.gradient};
    kernels::BakeOutcome baked = kernels::bake(mOptions.backend, mXyz, settings);
    out.bakeSeconds = since(t0);
    out.backend = baked.used;
    out.device = baked.device;
    out.dropped = mStep.droppedNonFinite + baked.skipped;
    out.particles = mStep.count() - baked.skipped;
    if (baked.skipped)
        out.warnings.push_back("step " + std::to_string(i) + ": " + std::to_string(baked.skipped) +
                               " particles lie too far from the grid frame to be placed (beyond "
                               "2^23 voxels) and were skipped");

    BakedStep& s = out.step;
    s.blocks = std::move(baked.blocks);
    s.frame = {mPlan.frameOrigin, mPlan.voxelSize};
    s.hasGradient = mOptions.gradient;
    s.meta.step = std::int64_t(i);
    s.meta.time = mStep.time;
    s.meta.radius = mPlan.radius;
    s.meta.k = mPlan.k;
    s.meta.voxelSize = mPlan.voxelSize;
    s.meta.maxDensity = s.blocks.maxDensity;
    s.meta.particles = out.particles;
    s.meta.version = plume::versionString();
    s.meta.source = source.key();

    if (mDisk) {
        t0 = Clock::now();
        out.bytesWritten = mDisk->store(source, p, mDataset.stepCount(), s, !haveDensity);
        out.writeSeconds = since(t0);
    }
    return out;
}

}  // namespace plume::cache
