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
    : mDataset(dataset), mPlan(std::move(plan)), mOptions(options), mDisk(disk) {
    // The AO comes from the step's density when there is one, else from its own: say which in its key.
    if (mOptions.occlusion) mOptions.occlusion->fromStepDensity = mOptions.density;
}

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
    input.fromDisk.reset();
    input.particles.reset();
    input.occlusion.reset();
    input.readSeconds = 0;
    input.warnings.clear();
    if (mDisk && !mOptions.force && mOptions.occlusion)
        input.occlusion = loadOcclusion(*mDisk, input.source, params(), *mOptions.occlusion, i, &input.warnings);
    if (!mDisk || mOptions.force || !mOptions.density) return std::nullopt;
    const DensityParams p = params();
    const auto t0 = Clock::now();
    if (auto hit = mDisk->load(input.source, p, i, mOptions.gradient, &input.warnings)) {
        // The density is on disk; the particles come from the file, a missing AO from bake().
        if (mOptions.particles || (mOptions.occlusion && !input.occlusion)) {
            input.fromDisk = std::move(*hit);
            return std::nullopt;
        }
        StepOutcome out;
        out.step = std::move(*hit);
        out.fromDisk = true;
        out.loadSeconds = since(t0);
        out.particles = out.step.meta.particles;
        out.step.occlusion = std::move(input.occlusion);
        input.occlusion.reset();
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
        input.fromDisk.reset();
        input.warnings.clear();
    }
    ingest::ReadRequest request;
    if (mOptions.particles) request.attributes = attributesToRead(*mOptions.particles);
    mDataset.readStep(i, request, mStep);
    const bool aoDensity = mOptions.occlusion && !mOptions.density && !input.occlusion;  // AO needs its own
    if ((mOptions.density && !input.fromDisk) || aoDensity) ingest::bakeInput(mStep, mPlan, input.xyz);
    else input.xyz.clear();
    if (mOptions.particles) {
        input.particles = makeParticleSet(mStep, *mOptions.particles, mPlan.frameOrigin,
                                          float(mPlan.k > 0 ? mPlan.radius / mPlan.k : mPlan.radius));
        ++mParticleProducts;
    } else {
        input.particles.reset();
    }
    input.time = mStep.time;
    input.count = mStep.count();
    input.droppedNonFinite = mStep.droppedNonFinite;
    input.readSeconds = since(t0);
    input.warnings.insert(input.warnings.end(), mStep.warnings.begin(), mStep.warnings.end());
}

StepOutcome StepBaker::bake(StepInput& in) const {
    StepOutcome out;
    out.readSeconds = in.readSeconds;
    out.warnings = in.warnings;
    const std::size_t i = in.step;
    if (in.fromDisk || !mOptions.density) {  // nothing to bake: the density is on disk or not wanted
        if (in.fromDisk) {
            out.step = std::move(*in.fromDisk);
            out.fromDisk = true;
            in.fromDisk.reset();
        } else {
            out.step.frame = {mPlan.frameOrigin, mPlan.voxelSize};
            out.step.meta.step = std::int64_t(i);
            out.step.meta.time = in.time;
            out.step.meta.radius = mPlan.radius;
            out.step.meta.k = mPlan.k;
            out.step.meta.voxelSize = mPlan.voxelSize;
            out.step.meta.particles = in.count;
            out.step.meta.version = plume::versionString();
            out.step.meta.source = in.source.key();
        }
        out.particles = out.step.meta.particles;
        out.dropped = in.droppedNonFinite;
        out.step.particles = std::move(in.particles);
        in.particles.reset();
        attachOcclusion(out, in);
        return out;
    }

    auto t0 = std::chrono::steady_clock::now();
    const kernels::KdeSettings settings = mPlan.settings(mOptions.gradient);
    kernels::BakeOutcome baked = kernels::bake(mOptions.backend, in.xyz, settings);
    ++mDensityBakes;
    if (settings.gradient) ++mGradientBakes;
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
    s.particles = std::move(in.particles);
    in.particles.reset();

    if (mDisk && mOptions.deferStore) {
        out.pendingStore = StepOutcome::PendingStore{in.source, !in.densityOnDisk};
    } else if (mDisk) {
        t0 = std::chrono::steady_clock::now();
        out.bytesWritten = mDisk->guardWrite(
            [&] { return mDisk->store(in.source, params(), mDataset.stepCount(), s, !in.densityOnDisk); }, &out.warnings);
        out.writeSeconds = since(t0);
    }
    attachOcclusion(out, in);
    return out;
}

std::size_t StepBaker::store(const BakedStep& step, const StepOutcome::PendingStore& pending,
                             std::vector<std::string>* warnings) const {
    if (!mDisk) return 0;
    return mDisk->guardWrite(
        [&] { return mDisk->store(pending.source, params(), mDataset.stepCount(), step, pending.writeDensity); },
        warnings);
}

void StepBaker::attachOcclusion(StepOutcome& out, StepInput& in) const {
    if (!mOptions.occlusion) return;
    if (in.occlusion) {  // from disk
        out.step.occlusion = std::move(in.occlusion);
        in.occlusion.reset();
        return;
    }
    const OcclusionParams& ao = *mOptions.occlusion;
    const auto t0 = std::chrono::steady_clock::now();
    kernels::OcclusionGrid grid;
    if (mOptions.density) {
        grid = kernels::bakeOcclusion(out.step.blocks, out.step.frame, ao.settings());
    } else {  // a density at the AO voxel (2h) for the AO alone, dropped once it is used
        const DensityParams p = params();
        const double h = occlusionDensityVoxel(p, ao);
        kernels::KdeSettings s = mPlan.settings(false);
        s.voxelSize = h;
        const kernels::BakeOutcome d = kernels::bake(mOptions.backend, in.xyz, s);
        ++mOcclusionDensityBakes;
        grid = kernels::bakeOcclusion(d.blocks, {mPlan.frameOrigin, h}, ao.settings());
    }
    ++mOcclusionBakes;
    out.occlusionSeconds = since(t0);
    if (mDisk)
        out.bytesWritten += mDisk->guardWrite(
            [&] { return storeOcclusion(*mDisk, in.source, params(), ao, in.step, grid); }, &out.warnings);
    out.step.occlusion = std::move(grid);
}

}  // namespace plume::cache
