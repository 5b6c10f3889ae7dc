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
    if (auto hit = load(i, mInput)) return std::move(*hit);
    read(i, mInput);
    return bake(mInput);
}

std::optional<StepOutcome> StepBaker::load(std::size_t i, StepInput& input) const {
    using Clock = std::chrono::steady_clock;
    input.step = i;
    input.source = mDataset.source();
    input.densityOnDisk = false;
    input.readSeconds = 0;
    input.warnings.clear();
    if (!mDisk || mOptions.force) return std::nullopt;
    const DensityParams p = params();
    const auto t0 = Clock::now();
    if (auto hit = mDisk->load(input.source, p, i, mOptions.gradient, &input.warnings)) {
        StepOutcome out;
        out.step = std::move(*hit);
        out.fromDisk = true;
        out.loadSeconds = since(t0);
        out.particles = out.step.meta.particles;
        return out;
    }
    // The density alone may be there when the gradient is asked for later: keep it.
    input.densityOnDisk = mOptions.gradient && mDisk->load(input.source, p, i, false, nullptr).has_value();
    return std::nullopt;
}

void StepBaker::read(std::size_t i, StepInput& input) {
    const auto t0 = std::chrono::steady_clock::now();
    if (input.step != i || input.source.path.empty()) {  // read without load(): start afresh
        input.step = i;
        input.source = mDataset.source();
        input.densityOnDisk = false;
        input.warnings.clear();
    }
    mDataset.readStep(i, {}, mStep);
    ingest::bakeInput(mStep, mPlan, input.xyz);
    input.time = mStep.time;
    input.count = mStep.count();
    input.droppedNonFinite = mStep.droppedNonFinite;
    input.readSeconds = since(t0);
    input.warnings.insert(input.warnings.end(), mStep.warnings.begin(), mStep.warnings.end());
}

StepOutcome StepBaker::bake(const StepInput& in) const {
    StepOutcome out;
    out.readSeconds = in.readSeconds;
    out.warnings = in.warnings;
    const std::size_t i = in.step;

    auto t0 = std::chrono::steady_clock::now();
    const kernels::KdeSettings settings{mPlan.radius, mPlan.voxelSize, mOptions.gradient};
    kernels::BakeOutcome baked = kernels::bake(mOptions.backend, in.xyz, settings);
    out.bakeSeconds = since(t0);
    out.backend = baked.used;
    out.device = baked.device;
    out.dropped = in.droppedNonFinite + baked.skipped;
    out.particles = in.count - baked.skipped;
    if (baked.skipped)
        out.warnings.push_back("step " + std::to_string(i) + ": " + std::to_string(baked.skipped) +
                               " particles lie too far from the grid frame to be placed (beyond "
                               "2^23 voxels) and were skipped");

    BakedStep& s = out.step;
    s.blocks = std::move(baked.blocks);
    s.frame = {mPlan.frameOrigin, mPlan.voxelSize};
    s.hasGradient = mOptions.gradient;
    s.meta.step = std::int64_t(i);
    s.meta.time = in.time;
    s.meta.radius = mPlan.radius;
    s.meta.k = mPlan.k;
    s.meta.voxelSize = mPlan.voxelSize;
    s.meta.maxDensity = s.blocks.maxDensity;
    s.meta.particles = out.particles;
    s.meta.version = plume::versionString();
    s.meta.source = in.source.key();

    if (mDisk) {
        t0 = std::chrono::steady_clock::now();
        out.bytesWritten = mDisk->store(in.source, params(), mDataset.stepCount(), s, !in.densityOnDisk);
        out.writeSeconds = since(t0);
    }
    return out;
}

}  // namespace plume::cache
