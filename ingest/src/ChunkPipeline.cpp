// SPDX-License-Identifier: MIT
#include "ChunkPipeline.h"

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

namespace plume::ingest::pipeline {

namespace {

// One helper thread for the process, lent to one reader's step at a time. Chunks are
// counted from the helper's start (monotonic), so a step needs no reset handshake: `posted`
// chunks were read, `claimed` were taken by a converter, `done` were converted. Either thread
// claims the next posted chunk; converts run in chunk order (each waits for the one before).
// The caller, needing a slot back, converts a chunk the helper has not taken yet itself: on a
// loaded machine, where the helper may wait for a core, a step costs about what it costs
// inline instead of waiting for the helper's turn.
class Helper {
  public:
    Helper() : mThread([this] { loop(); }) { mThread.detach(); }

    std::mutex busy;  // held by the step using the helper

    void run(std::size_t count, const std::function<void(std::size_t, int)>& read,
             const std::function<void(std::size_t, int)>& convert) {
        mConvert = &convert;
        mError = nullptr;
        mFailed.store(false, std::memory_order_relaxed);
        mBase = mPosted.load(std::memory_order_relaxed);  // == claimed == done: idle
        try {
            for (std::size_t k = 0; k < count; ++k) {
                if (k >= 2) drain(mBase + k - 1);  // chunk k - 2 converted: its slot is free
                if (mFailed.load(std::memory_order_acquire)) break;
                read(k, static_cast<int>(k % 2));
                mPosted.store(mBase + k + 1, std::memory_order_release);
                mPosted.notify_one();
            }
        } catch (...) {
            drain(mPosted.load(std::memory_order_relaxed));
            throw;
        }
        drain(mPosted.load(std::memory_order_relaxed));
        if (mFailed.load(std::memory_order_acquire)) std::rethrow_exception(mError);
    }

  private:
    // Takes the next posted chunk, if any is left: its absolute index.
    std::optional<std::uint64_t> claim() {
        std::uint64_t c = mClaimed.load(std::memory_order_relaxed);
        while (c < mPosted.load(std::memory_order_acquire))
            if (mClaimed.compare_exchange_weak(c, c + 1, std::memory_order_acq_rel)) return c;
        return std::nullopt;
    }

    // Converts claimed chunk c once the chunks before it are done (ordered, so one at a time).
    void convertClaimed(std::uint64_t c) {
        for (std::uint64_t d; (d = mDone.load(std::memory_order_acquire)) < c;)
            mDone.wait(d, std::memory_order_acquire);
        const std::uint64_t k = c - mBase;
        if (!mFailed.load(std::memory_order_relaxed)) {
            try {
                (*mConvert)(static_cast<std::size_t>(k), static_cast<int>(k % 2));
            } catch (...) {
                mError = std::current_exception();
                mFailed.store(true, std::memory_order_release);
            }
        }
        mDone.store(c + 1, std::memory_order_release);
        mDone.notify_all();
    }

    // The caller: until `target` chunks are done, converting those the helper has not taken.
    void drain(std::uint64_t target) {
        for (std::uint64_t d; (d = mDone.load(std::memory_order_acquire)) < target;) {
            if (const auto c = claim())
                convertClaimed(*c);
            else
                mDone.wait(d, std::memory_order_acquire);  // the helper has them all
        }
    }

    [[noreturn]] void loop() {
        for (;;) {
            const std::uint64_t posted = mPosted.load(std::memory_order_acquire);
            if (const auto c = claim())
                convertClaimed(*c);
            else
                mPosted.wait(posted, std::memory_order_acquire);
        }
    }

    std::atomic<std::uint64_t> mPosted{0}, mClaimed{0}, mDone{0};
    // Set by the caller while no chunk is posted; read by a converter after it claims one.
    const std::function<void(std::size_t, int)>* mConvert = nullptr;
    std::uint64_t mBase = 0;
    std::exception_ptr mError;  // written by the one converter at a time
    std::atomic<bool> mFailed{false};
    std::thread mThread;
};

Helper& helper() {
    static Helper* h = new Helper;  // never destroyed: its thread may outlive static teardown
    return *h;
}

}  // namespace

bool helperEnabled() {
    static const bool cores = std::thread::hardware_concurrency() > 1;
    const char* env = std::getenv("PLUME_READ_HELPER");
    return cores && !(env && std::strcmp(env, "0") == 0);
}

void run(std::size_t count, const std::function<void(std::size_t, int)>& read,
         const std::function<void(std::size_t, int)>& convert) {
    if (count > 1 && helperEnabled()) {
        Helper& h = helper();
        std::unique_lock lock(h.busy, std::try_to_lock);
        if (lock) return h.run(count, read, convert);
    }
    for (std::size_t k = 0; k < count; ++k) {
        read(k, static_cast<int>(k % 2));
        convert(k, static_cast<int>(k % 2));
    }
}

}  // namespace plume::ingest::pipeline
