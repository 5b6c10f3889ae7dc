// SPDX-License-Identifier: MIT
#include "plume/cache/Workspace.h"

#include <cstdarg>
#include <cstdio>

#include "plume/Error.h"
#include "plume/cache/StepBakerSource.h"

namespace plume::cache {

namespace {

[[gnu::format(printf, 1, 2)]] std::string printed(const char* format, ...) {
    char buf[512];
    std::va_list args;
    va_start(args, format);
    std::vsnprintf(buf, sizeof buf, format, args);
    va_end(args);
    return buf;
}

}  // namespace

Workspace::Workspace(WorkspaceOptions options)
    : mOptions(std::move(options)),
      mDataset(ingest::Dataset::open(mOptions.file, mOptions.open)),
      mDisk(mOptions.cacheRoot.empty() ? DiskCache::defaultRoot() : mOptions.cacheRoot),
      mResolved(kernels::resolveBackend(mOptions.backend, &mResolvedWhy)) {}

Workspace::~Workspace() = default;

const ingest::BakePlan& Workspace::plan(const ingest::BakePlanOptions& options) {
    if (mPlan) throw plume::Error("internal: the workspace's bake is planned once");
    ingest::requireReadableStep(mDataset);  // else "no step has particles" hides why
    // The first step's extent from the disk cache (a baked sequence plans without reading its
    // first step: 2 GB at 1e8), or read by the plan and recorded there once the plan holds.
    // Best effort: a cache that cannot be written only costs the read next time.
    const ingest::SourceIdentity source = mDataset.source();
    bool record = false;
    if (mDataset.stepCount() > 0 && !mDataset.knowsFirstStepExtent()) {
        if (auto known = mDisk.loadExtent(source, 0))
            mDataset.provideFirstStepExtent(std::move(*known));
        else
            record = !mDataset.step(0).problem && mDataset.step(0).count > 0;
    }
    ingest::BakePlanOptions o = options;
    o.deferGridCheck = true;
    mPlan = ingest::planBake(mDataset, o);
    if (record && mDataset.knowsFirstStepExtent()) {
        try {
            mDisk.storeExtent(source, 0, mDataset.firstStepExtent());
        } catch (const std::exception&) {
        }
    }
    return *mPlan;
}

const ingest::BakePlan& Workspace::plan() const {
    if (!mPlan) throw plume::Error("internal: the workspace's bake is not planned yet");
    return *mPlan;
}

DensityParams Workspace::params() const {
    const ingest::BakePlan& p = plan();
    return {p.radius, p.voxelSize, p.frameOrigin};
}

StepBaker Workspace::baker(ProductRequest products, bool force, bool deferStore) {
    return StepBaker(mDataset, plan(), bakerOptions(std::move(products), force, deferStore),
                     &mDisk);
}

std::unique_ptr<StepBakerSource> Workspace::source(ProductRequest products) {
    return std::make_unique<StepBakerSource>(
        mDataset, plan(), bakerOptions(std::move(products), false, false), &mDisk);
}

StepBakerOptions Workspace::bakerOptions(ProductRequest products, bool force,
                                         bool deferStore) const {
    StepBakerOptions o{std::move(products), mOptions.backend, force, deferStore};
    o.memoryBytes = mOptions.bakeMemory;
    o.memoryFlag = mOptions.memoryFlag;
    return o;
}

BakeIndex Workspace::index() const {
    return mDisk.index(mDataset.source(), params());
}

std::optional<double> Workspace::allStepsMax() const {
    return index().allStepsMax();
}

std::vector<std::string> Workspace::header(const ProductRequest& products) const {
    const ingest::BakePlan& p = plan();
    std::vector<std::string> lines;
    lines.push_back(printed("  kernel   r = %.6g (k = %g, V = %.6g from %s, N = %zu)", p.radius,
                            p.k, p.seedVolume, p.seedVolumeFrom.c_str(), p.seedCount));
    lines.push_back(printed("  voxel    h = %.6g (r/%.3g)", p.voxelSize, p.radius / p.voxelSize));
    lines.push_back(printed("  backend  %s%s", kernels::backendName(mResolved),
                            mResolvedWhy.empty() ? "" : (" (" + mResolvedWhy + ")").c_str()));
    lines.push_back("  cache    " + mDisk.folder(mDataset.source(), params()).string());
    lines.push_back("  products " + products.describe());
    return lines;
}

const std::vector<std::string>& Workspace::warnings() const {
    return plan().warnings;
}

}  // namespace plume::cache
