// SPDX-License-Identifier: MIT
#include "plume/cache/StepBakerSource.h"

namespace plume::cache {

struct StepBakerSource::BakerInput final : StepSource::Input {
    StepInput in;
};

namespace {

/// Blocks grow by push_back/resize, so up to half of a vector's capacity is never touched: the
/// budget counts capacity (what is allocated), and a trimmed step is what it really holds.
/// The copy costs a few percent of a load or a bake.
BakedStep trimmed(BakedStep s) {
    s.blocks.origins.shrink_to_fit();
    s.blocks.density.shrink_to_fit();
    s.blocks.gradient.shrink_to_fit();
    return s;  // a particle product is built at its exact size
}

}  // namespace

StepBakerSource::StepBakerSource(const ingest::Dataset& dataset, ingest::BakePlan plan,
                                 StepBakerOptions options, DiskCache* disk)
    : mBaker(dataset, std::move(plan), std::move(options), disk), mStepCount(dataset.stepCount()) {}

std::unique_ptr<StepSource::Input> StepBakerSource::takeInput() {
    std::lock_guard lk(mPoolMutex);
    if (mPool.empty()) return std::make_unique<BakerInput>();
    std::unique_ptr<Input> in = std::move(mPool.back());
    mPool.pop_back();
    return in;
}

void StepBakerSource::recycle(std::unique_ptr<Input> input) {
    if (!input) return;
    std::lock_guard lk(mPoolMutex);
    // Enough for every thread's step in flight; more would only hold memory.
    if (mPool.size() < 4) mPool.push_back(std::move(input));
}

StepSource::Fetched StepBakerSource::fetch(std::size_t step, std::stop_token cancel) {
    std::unique_ptr<Input> input = takeInput();
    StepInput& in = static_cast<BakerInput&>(*input).in;
    Fetched f;
    if (auto hit = mBaker.load(step, in)) {
        f.step = trimmed(std::move(hit->step));
        f.warnings = std::move(hit->warnings);
        recycle(std::move(input));
        return f;
    }
    {
        std::lock_guard lk(mReadMutex);
        if (cancel.stop_requested()) {  // waited for the reader and is no longer wanted
            recycle(std::move(input));
            throw StepCacheError("cancelled");
        }
        mBaker.read(step, in);
    }
    f.input = std::move(input);  // its warnings travel with it and come back from bake()
    return f;
}

BakedStep StepBakerSource::bake(std::size_t /*step*/, Input& input,
                                std::vector<std::string>& warnings, std::stop_token cancel) {
    StepInput& in = static_cast<BakerInput&>(input).in;
    std::lock_guard lk(mBakeMutex);
    if (cancel.stop_requested()) throw StepCacheError("cancelled");
    StepOutcome o = mBaker.bake(in);
    warnings.insert(warnings.end(), o.warnings.begin(), o.warnings.end());
    {
        std::lock_guard pl(mPoolMutex);
        mLastDevice = o.device;
    }
    return trimmed(std::move(o.step));
}

std::string StepBakerSource::lastDevice() const {
    std::lock_guard lk(mPoolMutex);
    return mLastDevice;
}

}  // namespace plume::cache
