// SPDX-License-Identifier: MIT
// The streaming cache: baked steps in memory under a hard byte budget, fetched (disk cache or
// file read, on I/O threads) and baked (on compute threads) ahead of the playhead in the playing
// direction, evicted by distance from the playhead in playing order. A request returns at once;
// the caller never waits on a bake. No OpenVDB, HDF5 or TBB here: the cache's own threading is
// std::thread, so the thread sanitizer sees all of it (tests/cache/step_cache_test.cpp).
#pragma once
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include "plume/Error.h"
#include "plume/cache/BakedStep.h"
#include "plume/cache/PlayOrder.h"

namespace plume::cache {

/// Misuse of the streaming cache (a step outside the range, a zero budget).
class StepCacheError : public plume::Error {
  public:
    using plume::Error::Error;
};

/// Where the cache's steps come from, in two stages so that reads and bakes overlap. fetch()
/// may run on several I/O threads at once and bake() on several compute threads, both at the
/// same time: a source must allow that. A stage that throws makes that step an error (shown,
/// not retried, until clearFailures()); playback goes on. `cancel` is raised when the step is no
/// longer wanted (a scrub) or the cache closes: a source may stop early by throwing.
class StepSource {
  public:
    /// What fetch() hands to bake(): the source's own type (e.g. particles read from a file).
    struct Input {
        virtual ~Input() = default;
    };
    struct Fetched {
        std::optional<BakedStep> step;  ///< finished already (e.g. a disk cache hit), or
        std::unique_ptr<Input> input;   ///< what bake() needs to compute it
        std::vector<std::string> warnings;
    };

    virtual ~StepSource() = default;
    virtual std::size_t stepCount() const = 0;
    /// I/O stage.
    virtual Fetched fetch(std::size_t step, std::stop_token cancel) = 0;
    /// Compute stage; appends warnings for the step to `warnings`.
    virtual BakedStep bake(std::size_t step, Input& input, std::vector<std::string>& warnings,
                           std::stop_token cancel) = 0;
    /// Takes back an input the cache is done with, for reuse (fresh pages per step cost more
    /// than keeping a buffer). Called outside the cache's lock.
    virtual void recycle(std::unique_ptr<Input> input) { input.reset(); }
};

/// What the cache holds, seen at every change of its accounting (for tests and logs).
struct CacheEvent {
    enum class Kind { Insert, Evict, Drop };  ///< Drop: arrived, but everything resident is nearer
    Kind kind = Kind::Insert;
    std::size_t step = 0;
    std::size_t bytes = 0;          ///< the step's
    std::size_t residentBytes = 0;  ///< after the change
    std::size_t budgetBytes = 0;
};

struct StepCacheOptions {
    std::size_t memoryBudget = std::size_t(512)
                               << 20;  ///< bytes of baked steps held: a hard ceiling
    /// The GPU budget, reported only (`plume play --gpu-memory`: the headless player uploads
    /// nothing). The viewer keeps its uploaded volumes within its own figure
    /// (render::ViewerOptions::gpuMemoryBudget). 0: unused.
    std::size_t gpuMemoryBudget = 0;
    unsigned ioThreads = 1;
    unsigned computeThreads = 1;
    bool prefetch = true;          ///< false: only the requested step is fetched
    std::size_t initialDepth = 2;  ///< prefetch depth before any load or bake has been timed
    std::size_t maxDepth = 256;
    double headroom = 2.0;  ///< the depth covers this many times the expected latency
    /// ... and at least this much playback time, when the budget holds it: fast loads (compact
    /// steps: 4 ms) would otherwise give a depth of 2, which a loaded machine's scheduling
    /// delays (170-270 ms measured at load 8 on 2 cores) turn into stalls.
    double minLeadSeconds = 0.3;
    double ewmaWeight = 0.25;  ///< weight of the newest sample in the moving averages
    /// Called at every insert, eviction and drop, under the cache's lock: must not call back
    /// into the cache.
    std::function<void(const CacheEvent&)> observer;
};

struct Playback {
    PlayOrder order;             ///< range, loop, ping-pong
    int direction = +1;          ///< +1 forward, -1 backward
    double stepsPerSecond = 30;  ///< the target rate; 0: the measured rate of request()s
};

/// What request() answers.
struct StepView {
    enum class State { Ready, Pending, Failed };
    enum class Failure { None, Source, TooLarge };
    State state = State::Pending;
    std::size_t step = 0;
    /// Ready: this step. Pending: the nearest ready step, to show meanwhile (may be null).
    std::shared_ptr<const BakedStep> data;
    std::size_t shown = 0;  ///< the step `data` holds
    bool fromDisk = false;  ///< Ready: came whole from the fetch stage (disk cache)
    Failure failure = Failure::None;
    std::string error;  ///< Failed: why
};

/// A step's state for the timeline.
enum class StepState { Absent, Queued, Loading, Baking, Ready, Failed };
const char* stepStateName(StepState s) noexcept;

struct StepCacheStats {
    std::size_t budgetBytes = 0, residentBytes = 0, peakResidentBytes = 0, residentSteps = 0;
    /// StepCacheOptions::gpuMemoryBudget, reported. The cache holds nothing on the GPU: the
    /// viewer's resident volumes are counted by the renderer (render::VolumeRenderer::residency).
    std::size_t gpuBudgetBytes = 0;
    std::uint64_t hits = 0;    ///< playhead steps ready when first requested
    std::uint64_t misses = 0;  ///< playhead steps not ready when first requested
    std::uint64_t evictions = 0;
    std::uint64_t cancelled = 0;  ///< queued or running work dropped because no longer wanted
    std::uint64_t dropped = 0;    ///< finished steps not admitted (everything resident nearer)
    std::uint64_t failures = 0;
    std::uint64_t loads = 0;        ///< steps that came whole from the fetch stage
    std::uint64_t bakes = 0;        ///< steps computed by the bake stage
    std::uint64_t generation = 0;   ///< scrubs and playback changes so far
    std::size_t prefetchDepth = 0;  ///< steps wanted ahead of the playhead
    std::size_t ioQueue = 0, computeQueue = 0, running = 0;
    double loadSeconds = 0;  ///< moving average: fetch that gave a finished step
    double readSeconds = 0;  ///< moving average: fetch that gave an input to bake
    double bakeSeconds = 0;  ///< moving average: bake
    double playRate = 0;     ///< moving average of the playhead's steps per second
    std::size_t largestStepBytes = 0;
};

class StepCache {
  public:
    /// Starts the worker threads. Throws StepCacheError for a zero budget or no threads.
    explicit StepCache(StepSource& source, StepCacheOptions options = {});
    /// Prompt: queued work is dropped, running source calls are asked to stop (their `cancel`),
    /// and only they are waited for.
    ~StepCache();
    StepCache(const StepCache&) = delete;
    StepCache& operator=(const StepCache&) = delete;

    /// Order, direction and rate. Default: every step forward at 30 steps/s. Changing it
    /// starts a new generation (stale work is cancelled). Throws StepCacheError for a range
    /// outside the source.
    void setPlayback(const Playback& playback);
    Playback playback() const;

    /// Moves the playhead to `step` and returns at once: ready, pending (with the nearest ready
    /// step) or failed. A step other than the next in playing order is a scrub: a new
    /// generation. Throws StepCacheError for a step outside the range.
    StepView request(std::size_t step);
    /// Blocks until `step` is ready or failed, or `timeout` passes (then Pending). For
    /// harnesses and tests, never a render thread; does not move the playhead, so wait only
    /// for a step the playhead wants (request() it first).
    StepView waitFor(std::size_t step, std::chrono::milliseconds timeout);
    /// Blocks until no work is queued or running; false when `timeout` passed first.
    bool waitIdle(std::chrono::milliseconds timeout);

    StepState state(std::size_t step) const;
    /// Forgets recorded failures, so those steps are tried again when wanted.
    void clearFailures();
    /// Warnings from the source since the last call (e.g. a damaged disk entry, rebaked).
    std::vector<std::string> takeWarnings();
    StepCacheStats stats() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// Prefetch depth in steps from measured stage times and the playback rate: enough steps to
/// cover `headroom` times the expected latency of a step, or `cap` when the pipeline cannot keep
/// up with the rate at all (then buffering as far as the budget allows is the best it can do).
/// `hitFraction` is the share of steps the fetch stage serves whole. At least `minLeadSeconds`
/// of playback is covered too (within the cap).
struct DepthInputs {
    double loadSeconds = 0, readSeconds = 0, bakeSeconds = 0, hitFraction = 0;
    double stepsPerSecond = 0;
    unsigned ioThreads = 1, computeThreads = 1;
    double headroom = 2.0;
    double minLeadSeconds = 0;
};
std::size_t prefetchDepth(const DepthInputs& in, std::size_t cap) noexcept;

}  // namespace plume::cache
