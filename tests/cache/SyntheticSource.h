// SPDX-License-Identifier: MIT
// A step source for the streaming cache's tests: no files, no bake, every behaviour on a knob.
// Steps of chosen sizes (pages touched, so RSS sees them), disk hits or bakes, failures in
// either stage, a slow baker, and gates that hold a step's fetch until the test releases it
// (or the cache cancels it), so tests order events without sleeping.
#pragma once
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "plume/cache/StepCache.h"

namespace plume::test {

class SyntheticSource final : public cache::StepSource {
  public:
    explicit SyntheticSource(std::size_t steps, std::size_t stepBytes = std::size_t(64) << 10)
        : mSteps(steps), mDefaultBytes(stepBytes) {}

    // ---- knobs (any time, from the test thread) ----
    void setBytes(std::size_t step, std::size_t bytes) {
        locked([&] { mBytes[step] = bytes; });
    }
    /// Fetch serves the finished step (a disk hit) instead of an input to bake.
    void setDiskHits(bool on) {
        locked([&] { mDiskHits = on; });
    }
    void failFetch(std::size_t step, std::string why) {
        locked([&] { mFailFetch[step] = why; });
    }
    void failBake(std::size_t step, std::string why) {
        locked([&] { mFailBake[step] = why; });
    }
    void setBakeDelay(std::chrono::milliseconds d) {
        locked([&] { mBakeDelay = d; });
    }
    /// fetch(step) blocks until release(step), or until the cache cancels it.
    void hold(std::size_t step) {
        locked([&] { mHeld.insert(step); });
    }
    void release(std::size_t step) {
        locked([&] { mHeld.erase(step); });
        mCv.notify_all();
    }
    /// fetch(step) blocks until release(step), deaf to the cache's cancel (as a source that
    /// cannot stop mid-read): its result arrives after a scrub.
    void holdDeaf(std::size_t step) {
        locked([&] { mHeld.insert(step), mDeaf.insert(step); });
    }
    /// bake() of every step blocks until the cache cancels it (for shutdown tests).
    void holdBakes() {
        locked([&] { mHoldBakes = true; });
    }

    // ---- what happened ----
    /// Waits until fetch(step) has begun (a hang bound, not a timing assertion).
    bool waitFetchStarted(std::size_t step, std::chrono::seconds limit = std::chrono::seconds(60)) {
        std::unique_lock lk(mMutex);
        return mCv.wait_for(lk, limit,
                            [&] { return std::count(mFetched.begin(), mFetched.end(), step) > 0; });
    }
    bool waitBakeStarted(std::size_t step, std::chrono::seconds limit = std::chrono::seconds(60)) {
        std::unique_lock lk(mMutex);
        return mCv.wait_for(lk, limit,
                            [&] { return std::count(mBaked.begin(), mBaked.end(), step) > 0; });
    }
    std::vector<std::size_t> fetched() const { return copy(mFetched); }
    std::vector<std::size_t> baked() const { return copy(mBaked); }
    std::vector<std::size_t> cancelSeen() const { return copy(mCancelSeen); }
    int maxConcurrentFetches() const {
        std::lock_guard lk(mMutex);
        return mMaxFetching;
    }
    std::size_t bytesOf(std::size_t step) const {
        std::lock_guard lk(mMutex);
        return bytesLocked(step);
    }
    /// What BakedStep::bytes() reports for a step made to `bytes`.
    static std::size_t stepBytes(std::size_t bytes) { return make(0, bytes).bytes(); }

    // ---- StepSource ----
    std::size_t stepCount() const override { return mSteps; }

    Fetched fetch(std::size_t step, std::stop_token cancel) override {
        std::unique_lock lk(mMutex);
        mFetched.push_back(step);
        mMaxFetching = std::max(mMaxFetching, ++mFetching);
        mCv.notify_all();
        struct Done {
            int& n;
            ~Done() { --n; }
        } done{mFetching};
        if (mDeaf.count(step)) {
            mCv.wait(lk, [&] { return !mHeld.count(step); });
        } else if (!mCv.wait(lk, cancel, [&] { return !mHeld.count(step); })) {
            mCancelSeen.push_back(step);
            throw std::runtime_error("cancelled");
        }
        if (auto it = mFailFetch.find(step); it != mFailFetch.end())
            throw std::runtime_error(it->second);
        const std::size_t bytes = bytesLocked(step);
        Fetched f;
        if (mDiskHits) {
            f.step = make(step, bytes);
        } else {
            auto in = std::make_unique<SyntheticInput>();
            in->bytes = bytes;
            f.input = std::move(in);
        }
        return f;
    }

    cache::BakedStep bake(std::size_t step, Input& input, std::vector<std::string>& warnings,
                          std::stop_token cancel) override {
        std::unique_lock lk(mMutex);
        mBaked.push_back(step);
        mCv.notify_all();
        if (mHoldBakes) {
            mCv.wait(lk, cancel, [] { return false; });
            mCancelSeen.push_back(step);
            throw std::runtime_error("cancelled");
        }
        if (auto it = mFailBake.find(step); it != mFailBake.end())
            throw std::runtime_error(it->second);
        const auto delay = mBakeDelay;
        lk.unlock();
        if (delay.count() > 0) std::this_thread::sleep_for(delay);
        warnings.push_back("baked step " + std::to_string(step));
        return make(step, static_cast<SyntheticInput&>(input).bytes);
    }

  private:
    struct SyntheticInput final : Input {
        std::size_t bytes = 0;
    };

    static cache::BakedStep make(std::size_t step, std::size_t bytes) {
        cache::BakedStep s;
        const std::size_t floats = bytes > sizeof(s) ? (bytes - sizeof(s)) / sizeof(float) : 0;
        s.blocks.density.assign(floats, 1.0f);  // written: the pages are resident
        s.blocks.maxDensity = 1.0 + double(step % 7);
        s.meta.step = std::int64_t(step);
        s.meta.maxDensity = s.blocks.maxDensity;
        return s;
    }

    std::size_t bytesLocked(std::size_t step) const {
        const auto it = mBytes.find(step);
        return it == mBytes.end() ? mDefaultBytes : it->second;
    }
    template <class F>
    void locked(F f) {
        std::lock_guard lk(mMutex);
        f();
    }
    std::vector<std::size_t> copy(const std::vector<std::size_t>& v) const {
        std::lock_guard lk(mMutex);
        return v;
    }

    const std::size_t mSteps, mDefaultBytes;
    mutable std::mutex mMutex;
    std::condition_variable_any mCv;
    std::map<std::size_t, std::size_t> mBytes;
    std::map<std::size_t, std::string> mFailFetch, mFailBake;
    std::set<std::size_t> mHeld, mDeaf;
    bool mDiskHits = false, mHoldBakes = false;
    std::chrono::milliseconds mBakeDelay{0};
    std::vector<std::size_t> mFetched, mBaked, mCancelSeen;
    int mFetching = 0, mMaxFetching = 0;
};

}  // namespace plume::test
