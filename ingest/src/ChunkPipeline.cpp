// SPDX-License-Identifier: MIT
#include "ChunkPipeline.h"

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>

namespace plume::ingest::pipeline {

namespace {

// One helper thread for the process, lent to one reader's step at a time. Chunks are
// counted from the helper's start (monotonic), so a step needs no reset handshake.
class Helper {
  public:
    Helper() : mThread([this] { loop(); }) { mThread.detach(); }

    std::mutex busy;  // held by the step using the helper

    void run(std::size_t count, const std::function<void(std::size_t, int)>& read,
             const std::function<void(std::size_t, int)>& convert) {
        mConvert = &convert;
        mError = nullptr;
        mFailed.store(false, std::memory_order_relaxed);
        mBase = mPosted.load(std::memory_order_relaxed);  // == mDone: the helper is idle
        try {
            for (std::size_t k = 0; k < count; ++k) {
                if (k >= 2) waitDone(mBase + k - 1);  // chunk k - 2 converted: its slot is free
                if (mFailed.load(std::memory_order_acquire)) break;
                read(k, static_cast<int>(k % 2));
                mPosted.store(mBase + k + 1, std::memory_order_release);
                mPosted.notify_one();
            }
        } catch (...) {
            waitDone(mPosted.load(std::memory_order_relaxed));
            throw;
        }
        waitDone(mPosted.load(std::memory_order_relaxed));
        if (mFailed.load(std::memory_order_acquire)) std::rethrow_exception(mError);
    }

  private:
    void waitDone(std::uint64_t target) {
        for (std::uint64_t d; (d = mDone.load(std::memory_order_acquire)) < target;)
            mDone.wait(d, std::memory_order_acquire);
    }

    [[noreturn]] void loop() {
        for (std::uint64_t next = 0;; ++next) {
            mPosted.wait(next, std::memory_order_acquire);  // until chunk `next` is posted
            const std::uint64_t k = next - mBase;
            if (!mFailed.load(std::memory_order_relaxed)) {
                try {
                    (*mConvert)(static_cast<std::size_t>(k), static_cast<int>(k % 2));
                } catch (...) {
                    mError = std::current_exception();
                    mFailed.store(true, std::memory_order_release);
                }
            }
            mDone.store(next + 1, std::memory_order_release);
            mDone.notify_one();
        }
    }

    std::atomic<std::uint64_t> mPosted{0}, mDone{0};
    // Set by the caller while the helper is idle, read by it after it sees the next post.
    const std::function<void(std::size_t, int)>* mConvert = nullptr;
    std::uint64_t mBase = 0;
    std::exception_ptr mError;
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
