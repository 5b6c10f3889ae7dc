// SPDX-License-Identifier: MIT
// One mutex guards all of the cache's state; the source's stages run outside it, so a request
// from the render thread waits at most for another thread's bookkeeping, never for a read or a
// bake. Steps leave memory (an eviction's buffers are freed) outside the lock too.
#include "plume/cache/StepCache.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <utility>

#include "plume/Bytes.h"

namespace plume::cache {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Ewma {
    double value = 0;
    bool seeded = false;
    void add(double sample, double weight) {
        value = seeded ? value + weight * (sample - value) : sample;
        seeded = true;
    }
};

std::size_t absDiff(std::size_t a, std::size_t b) {
    return a > b ? a - b : b - a;
}

constexpr std::size_t kMaxWarnings = 1000;

}  // namespace

const char* stepStateName(StepState s) noexcept {
    switch (s) {
        case StepState::Queued:
            return "queued";
        case StepState::Loading:
            return "loading";
        case StepState::Baking:
            return "baking";
        case StepState::Ready:
            return "ready";
        case StepState::Failed:
            return "failed";
        case StepState::Absent:
            break;
    }
    return "absent";
}

std::size_t prefetchDepth(const DepthInputs& in, std::size_t cap) noexcept {
    if (!(in.stepsPerSecond > 0)) return std::min<std::size_t>(cap, 1);
    const double hit = std::clamp(in.hitFraction, 0.0, 1.0);
    const double io = hit * in.loadSeconds + (1 - hit) * in.readSeconds;
    const double compute = (1 - hit) * in.bakeSeconds;
    const double busiest = std::max(io / double(std::max(1u, in.ioThreads)),
                                    compute / double(std::max(1u, in.computeThreads)));
    // Slower than the playback rate: no depth keeps up, so buffer as far as the budget allows.
    if (!(busiest * in.stepsPerSecond < 1.0)) return cap;
    const double steps = std::max(std::ceil(in.headroom * (io + compute) * in.stepsPerSecond) + 1.0,
                                  std::ceil(in.minLeadSeconds * in.stepsPerSecond));
    return steps >= double(cap) ? cap : std::size_t(steps);
}

struct StepCache::Impl {
    enum class Stage { Io, Compute };
    struct Job {
        std::size_t step = 0;
        std::uint64_t generation = 0;
        std::stop_source stop;
        bool cancelCounted = false;
        std::unique_ptr<StepSource::Input> input;
    };
    struct Resident {
        std::shared_ptr<const BakedStep> data;
        std::size_t bytes = 0;
        bool fromDisk = false;
    };
    struct Failure {
        StepView::Failure kind = StepView::Failure::Source;
        std::string message;
    };
    struct Running {
        Job* job = nullptr;
        Stage stage = Stage::Io;
    };
    using Inputs = std::vector<std::unique_ptr<StepSource::Input>>;
    using Key = std::pair<std::size_t, std::size_t>;  // (playing distance, index distance)

    StepSource& source;
    const StepCacheOptions opt;
    const std::size_t stepCount;

    mutable std::mutex m;
    std::condition_variable ioCv, computeCv, changedCv;
    bool stopping = false;

    Playback play;
    int direction = +1;
    bool havePlayhead = false;
    std::size_t playhead = 0;
    std::optional<std::size_t> counted;  // the playhead step whose hit or miss is counted
    std::optional<Clock::time_point> lastAdvance;
    std::uint64_t generation = 0;

    std::map<std::size_t, Resident> resident;
    std::size_t residentBytes = 0;
    std::deque<std::size_t> ioQueue;  // nearest first
    std::vector<std::unique_ptr<Job>> computeQueue;
    std::map<std::size_t, Running> running;
    std::map<std::size_t, Failure> failed;
    std::vector<std::size_t> wanted;  // the playhead, then the prefetch window in playing order
    std::vector<std::string> warnings;
    std::size_t warningsLost = 0;
    std::vector<std::shared_ptr<const BakedStep>> evicted;  // freed outside the lock

    StepCacheStats counters;  // hits, misses, ... and the peak; the rest is filled by stats()
    Ewma load, read, bake, hitFraction, rate;
    std::size_t depth = 0;

    std::vector<std::thread> threads;

    Impl(StepSource& s, StepCacheOptions o)
        : source(s), opt(std::move(o)), stepCount(s.stepCount()) {
        play.order = {0, stepCount ? stepCount - 1 : 0, false, false};
        updateDepth();
    }

    // ---- everything below runs with `m` held, unless it says otherwise ----

    Key key(std::size_t s) const {
        if (!havePlayhead) return {PlayOrder::kNever, s};
        return {play.order.distance(playhead, direction, s), absDiff(s, playhead)};
    }

    bool isWanted(std::size_t s) const {
        return std::find(wanted.begin(), wanted.end(), s) != wanted.end();
    }

    bool inComputeQueue(std::size_t s) const {
        return std::any_of(computeQueue.begin(), computeQueue.end(),
                           [&](const auto& j) { return j->step == s; });
    }

    void countCancel(Job& job) {
        if (!job.cancelCounted) ++counters.cancelled;
        job.cancelCounted = true;
    }

    void updateDepth() {
        if (!opt.prefetch) {
            depth = 0;
            return;
        }
        std::size_t cap = std::min(opt.maxDepth, play.order.size() - 1);
        if (counters.largestStepBytes > 0) {
            // The playhead step plus `cap` more must fit the budget, or prefetch would thrash.
            const std::size_t fit = opt.memoryBudget / counters.largestStepBytes;
            cap = std::min(cap, fit > 0 ? fit - 1 : 0);
        }
        const double rateNow = play.stepsPerSecond > 0 ? play.stepsPerSecond : rate.value;
        if (!(load.seeded || bake.seeded) || !(rateNow > 0)) {
            depth = std::min(opt.initialDepth, cap);
            return;
        }
        depth = prefetchDepth({load.value, read.value, bake.value, hitFraction.value, rateNow,
                               opt.ioThreads, opt.computeThreads, opt.headroom, opt.minLeadSeconds},
                              cap);
    }

    /// Recomputes the wanted steps and the I/O queue from the playhead; drops queued work that is
    /// no longer wanted and asks running work to stop. Inputs to hand back go to `spare`.
    void replan(Inputs& spare) {
        wanted.clear();
        if (havePlayhead) {
            wanted.push_back(playhead);
            int dir = direction;
            std::size_t s = playhead;
            for (std::size_t guard = 0;
                 wanted.size() < depth + 1 && guard < 2 * play.order.size() + 2; ++guard) {
                const auto n = play.order.next(s, dir);
                if (!n) break;
                s = *n;
                if (!isWanted(s)) wanted.push_back(s);
            }
        }
        std::deque<std::size_t> queue;
        for (std::size_t s : wanted)
            if (!resident.count(s) && !failed.count(s) && !running.count(s) && !inComputeQueue(s))
                queue.push_back(s);
        for (std::size_t s : ioQueue)
            if (!isWanted(s)) ++counters.cancelled;
        ioQueue = std::move(queue);
        for (auto it = computeQueue.begin(); it != computeQueue.end();) {
            if (isWanted((*it)->step)) {
                ++it;
                continue;
            }
            countCancel(**it);
            spare.push_back(std::move((*it)->input));
            it = computeQueue.erase(it);
        }
        for (auto& [s, r] : running)
            if (!isWanted(s) && !r.job->stop.stop_requested()) {
                r.job->stop.request_stop();
                countCancel(*r.job);
            }
        if (!ioQueue.empty()) ioCv.notify_all();
    }

    void emit(CacheEvent::Kind kind, std::size_t step, std::size_t bytes) const {
        if (opt.observer) opt.observer({kind, step, bytes, residentBytes, opt.memoryBudget});
    }

    void fail(std::size_t step, StepView::Failure kind, std::string message) {
        failed[step] = {kind, std::move(message)};
        ++counters.failures;
    }

    /// Admits a finished step under the budget: evicts the resident steps the playhead reaches
    /// last (farthest in playing order, then farthest by index), but only ones farther than the
    /// newcomer; when none is, the newcomer is the one dropped.
    void admit(std::size_t step, const std::shared_ptr<const BakedStep>& data, bool fromDisk) {
        const std::size_t bytes = data->bytes();
        counters.largestStepBytes = std::max(counters.largestStepBytes, bytes);
        if (bytes > opt.memoryBudget) {
            fail(step, StepView::Failure::TooLarge,
                 "step " + std::to_string(step) + " needs " + formatBytes(double(bytes)) +
                     " in memory, more than the whole memory budget of " +
                     formatBytes(double(opt.memoryBudget)));
            return;
        }
        if (resident.count(step)) return;
        const Key mine = key(step);
        while (residentBytes + bytes > opt.memoryBudget) {
            auto victim = resident.begin();
            Key worst = key(victim->first);
            for (auto it = std::next(resident.begin()); it != resident.end(); ++it)
                if (const Key k = key(it->first); k > worst) victim = it, worst = k;
            if (!(worst > mine)) {
                ++counters.dropped;
                emit(CacheEvent::Kind::Drop, step, bytes);
                return;
            }
            residentBytes -= victim->second.bytes;
            ++counters.evictions;
            emit(CacheEvent::Kind::Evict, victim->first, victim->second.bytes);
            evicted.push_back(std::move(victim->second.data));
            resident.erase(victim);
        }
        resident.emplace(step, Resident{data, bytes, fromDisk});
        residentBytes += bytes;
        if (residentBytes > opt.memoryBudget) {  // always on: the budget is a promise
            std::fprintf(stderr, "plume: StepCache accounting broken: %zu resident > %zu budget\n",
                         residentBytes, opt.memoryBudget);
            std::abort();
        }
        counters.peakResidentBytes = std::max(counters.peakResidentBytes, residentBytes);
        emit(CacheEvent::Kind::Insert, step, bytes);
    }

    StepView view(std::size_t step) const {
        StepView v;
        v.step = step;
        if (const auto it = resident.find(step); it != resident.end()) {
            v.state = StepView::State::Ready;
            v.data = it->second.data;
            v.shown = step;
            v.fromDisk = it->second.fromDisk;
            return v;
        }
        if (const auto it = failed.find(step); it != failed.end()) {
            v.state = StepView::State::Failed;
            v.failure = it->second.kind;
            v.error = it->second.message;
            return v;
        }
        // Nearest ready step; on a tie the one already passed (what was on screen).
        std::size_t best = PlayOrder::kNever;
        for (const auto& [s, r] : resident) {
            const std::size_t d = absDiff(s, step);
            const bool behind = direction >= 0 ? s < step : s > step;
            if (d < best || (d == best && behind)) best = d, v.data = r.data, v.shown = s;
        }
        return v;
    }

    void addWarnings(std::vector<std::string>& w) {
        for (std::string& s : w) {
            if (warnings.size() < kMaxWarnings)
                warnings.push_back(std::move(s));
            else
                ++warningsLost;
        }
    }

    bool stale(const Job& job) const {
        return (job.generation != generation || job.stop.stop_requested()) && !isWanted(job.step);
    }

    // ---- worker threads ----

    void ioLoop() {
        std::unique_lock lk(m);
        for (;;) {
            ioCv.wait(lk, [&] {
                return stopping || (!ioQueue.empty() && computeQueue.size() < opt.computeThreads);
            });
            if (stopping) return;
            auto job = std::make_unique<Job>();
            job->step = ioQueue.front();
            job->generation = generation;
            ioQueue.pop_front();
            running[job->step] = {job.get(), Stage::Io};
            const std::stop_token token = job->stop.get_token();
            lk.unlock();

            StepSource::Fetched f;
            std::string error;
            bool ok = true;
            const auto t0 = Clock::now();
            try {
                f = source.fetch(job->step, token);
                if (!f.step && !f.input)
                    ok = false, error = "the source gave neither a step nor its input";
            } catch (const std::exception& e) {
                ok = false, error = e.what();
            } catch (...) {
                ok = false, error = "unknown error";
            }
            const double dt = secondsSince(t0);
            std::shared_ptr<const BakedStep> data;
            if (ok && f.step) data = std::make_shared<const BakedStep>(std::move(*f.step));
            Inputs spare;

            lk.lock();
            running.erase(job->step);
            addWarnings(f.warnings);
            if (!stopping) {
                if (!ok) {
                    if (job->stop.stop_requested())
                        countCancel(*job);
                    else
                        fail(job->step, StepView::Failure::Source, error);
                } else if (data) {
                    load.add(dt, opt.ewmaWeight);
                    hitFraction.add(1.0, opt.ewmaWeight);
                    ++counters.loads;
                    admit(job->step, data, true);
                } else {
                    read.add(dt, opt.ewmaWeight);
                    hitFraction.add(0.0, opt.ewmaWeight);
                    if (stale(*job)) {
                        countCancel(*job);
                        spare.push_back(std::move(f.input));
                    } else {
                        job->input = std::move(f.input);
                        computeQueue.push_back(std::move(job));
                        computeCv.notify_one();
                    }
                }
                updateDepth();
                replan(spare);
            } else if (f.input) {
                spare.push_back(std::move(f.input));
            }
            changedCv.notify_all();
            auto freed = std::exchange(evicted, {});
            lk.unlock();
            release(spare, freed, data);
            lk.lock();
        }
    }

    void computeLoop() {
        std::unique_lock lk(m);
        for (;;) {
            computeCv.wait(lk, [&] { return stopping || !computeQueue.empty(); });
            if (stopping) return;
            auto nearest = std::min_element(
                computeQueue.begin(), computeQueue.end(),
                [&](const auto& a, const auto& b) { return key(a->step) < key(b->step); });
            std::unique_ptr<Job> job = std::move(*nearest);
            computeQueue.erase(nearest);
            running[job->step] = {job.get(), Stage::Compute};
            const std::stop_token token = job->stop.get_token();
            ioCv.notify_all();  // room in the backlog
            lk.unlock();

            std::vector<std::string> w;
            std::string error;
            std::shared_ptr<const BakedStep> data;
            const auto t0 = Clock::now();
            try {
                data = std::make_shared<const BakedStep>(
                    source.bake(job->step, *job->input, w, token));
            } catch (const std::exception& e) {
                error = e.what();
            } catch (...) {
                error = "unknown error";
            }
            const double dt = secondsSince(t0);
            Inputs spare;
            spare.push_back(std::move(job->input));

            lk.lock();
            running.erase(job->step);
            addWarnings(w);
            if (!stopping) {
                if (!data) {
                    if (job->stop.stop_requested())
                        countCancel(*job);
                    else
                        fail(job->step, StepView::Failure::Source, error);
                } else {
                    bake.add(dt, opt.ewmaWeight);
                    ++counters.bakes;
                    admit(job->step, data, false);
                }
                updateDepth();
                replan(spare);
            }
            changedCv.notify_all();
            auto freed = std::exchange(evicted, {});
            lk.unlock();
            release(spare, freed, data);
            lk.lock();
        }
    }

    /// Stops and joins the workers: queued work is dropped, running source calls are asked to
    /// stop and waited for. Without the lock.
    void shutdown() {
        std::vector<std::unique_ptr<Job>> dropped;
        {
            std::lock_guard lk(m);
            stopping = true;
            for (auto& [s, r] : running) r.job->stop.request_stop();
            ioQueue.clear();
            dropped = std::move(computeQueue);
            computeQueue.clear();
        }
        ioCv.notify_all();
        computeCv.notify_all();
        changedCv.notify_all();
        for (std::thread& t : threads)
            if (t.joinable()) t.join();
        threads.clear();
    }

    /// Without the lock: hands inputs back and lets go of steps (the last reference frees them).
    void release(Inputs& spare, std::vector<std::shared_ptr<const BakedStep>>& freed,
                 std::shared_ptr<const BakedStep>& data) {
        for (auto& in : spare)
            if (in) source.recycle(std::move(in));
        freed.clear();
        data.reset();
    }
};

StepCache::StepCache(StepSource& source, StepCacheOptions options) {
    if (options.memoryBudget == 0)
        throw StepCacheError("the memory budget is 0 bytes: nothing could be held");
    if (options.ioThreads == 0 || options.computeThreads == 0)
        throw StepCacheError("the step cache needs at least one I/O and one compute thread");
    if (source.stepCount() == 0) throw StepCacheError("the sequence has no steps");
    mImpl = std::make_unique<Impl>(source, std::move(options));
    Impl& d = *mImpl;
    try {
        for (unsigned i = 0; i < d.opt.ioThreads; ++i) d.threads.emplace_back([&d] { d.ioLoop(); });
        for (unsigned i = 0; i < d.opt.computeThreads; ++i)
            d.threads.emplace_back([&d] { d.computeLoop(); });
    } catch (...) {
        d.shutdown();
        throw;
    }
}

StepCache::~StepCache() {
    if (mImpl) mImpl->shutdown();
}

void StepCache::setPlayback(const Playback& playback) {
    Impl& d = *mImpl;
    if (playback.order.first > playback.order.last || playback.order.last >= d.stepCount)
        throw StepCacheError("steps " + std::to_string(playback.order.first) + ".." +
                             std::to_string(playback.order.last) + " are not within the " +
                             std::to_string(d.stepCount) + " steps of the sequence");
    Impl::Inputs spare;
    {
        std::lock_guard lk(d.m);
        d.play = playback;
        d.direction = playback.direction < 0 ? -1 : +1;
        d.play.direction = d.direction;
        ++d.generation;
        d.lastAdvance.reset();
        if (d.havePlayhead && !d.play.order.contains(d.playhead)) d.havePlayhead = false;
        d.updateDepth();
        d.replan(spare);
    }
    for (auto& in : spare) d.source.recycle(std::move(in));
}

Playback StepCache::playback() const {
    std::lock_guard lk(mImpl->m);
    Playback p = mImpl->play;
    p.direction = mImpl->direction;
    return p;
}

StepView StepCache::request(std::size_t step) {
    Impl& d = *mImpl;
    Impl::Inputs spare;
    StepView v;
    {
        std::lock_guard lk(d.m);
        if (!d.play.order.contains(step))
            throw StepCacheError("step " + std::to_string(step) + " is outside the steps played (" +
                                 std::to_string(d.play.order.first) + ".." +
                                 std::to_string(d.play.order.last) + ")");
        if (!d.havePlayhead || step != d.playhead) {
            int dir = d.direction;
            const auto next = d.havePlayhead ? d.play.order.next(d.playhead, dir) : std::nullopt;
            const auto now = Clock::now();
            if (next && *next == step) {
                d.direction = dir;  // a ping-pong end reverses it
                if (d.lastAdvance) {
                    const double dt = std::chrono::duration<double>(now - *d.lastAdvance).count();
                    if (dt > 0) d.rate.add(1.0 / dt, d.opt.ewmaWeight);
                }
            } else {
                ++d.generation;  // a scrub (or the first request): older work is re-validated
            }
            d.lastAdvance = now;
            d.havePlayhead = true;
            d.playhead = step;
            d.counted.reset();
            d.updateDepth();
            d.replan(spare);
        }
        v = d.view(step);
        if (d.counted != step && v.state != StepView::State::Failed) {
            ++(v.state == StepView::State::Ready ? d.counters.hits : d.counters.misses);
            d.counted = step;
        }
    }
    for (auto& in : spare) d.source.recycle(std::move(in));
    return v;
}

StepView StepCache::waitFor(std::size_t step, std::chrono::milliseconds timeout) {
    Impl& d = *mImpl;
    std::unique_lock lk(d.m);
    d.changedCv.wait_for(
        lk, timeout, [&] { return d.stopping || d.resident.count(step) || d.failed.count(step); });
    return d.view(step);
}

bool StepCache::waitIdle(std::chrono::milliseconds timeout) {
    Impl& d = *mImpl;
    std::unique_lock lk(d.m);
    return d.changedCv.wait_for(lk, timeout, [&] {
        return d.ioQueue.empty() && d.computeQueue.empty() && d.running.empty();
    });
}

StepState StepCache::state(std::size_t step) const {
    const Impl& d = *mImpl;
    std::lock_guard lk(d.m);
    if (d.resident.count(step)) return StepState::Ready;
    if (d.failed.count(step)) return StepState::Failed;
    if (const auto it = d.running.find(step); it != d.running.end())
        return it->second.stage == Impl::Stage::Io ? StepState::Loading : StepState::Baking;
    if (d.inComputeQueue(step)) return StepState::Baking;
    if (std::find(d.ioQueue.begin(), d.ioQueue.end(), step) != d.ioQueue.end())
        return StepState::Queued;
    return StepState::Absent;
}

void StepCache::clearFailures() {
    Impl& d = *mImpl;
    Impl::Inputs spare;
    {
        std::lock_guard lk(d.m);
        d.failed.clear();
        d.replan(spare);
    }
    for (auto& in : spare) d.source.recycle(std::move(in));
}

std::vector<std::string> StepCache::takeWarnings() {
    Impl& d = *mImpl;
    std::lock_guard lk(d.m);
    std::vector<std::string> out = std::exchange(d.warnings, {});
    if (d.warningsLost)
        out.push_back(std::to_string(d.warningsLost) + " more warnings were not kept");
    d.warningsLost = 0;
    return out;
}

StepCacheStats StepCache::stats() const {
    const Impl& d = *mImpl;
    std::lock_guard lk(d.m);
    StepCacheStats s = d.counters;
    s.budgetBytes = d.opt.memoryBudget;
    s.residentBytes = d.residentBytes;
    s.residentSteps = d.resident.size();
    s.gpuBudgetBytes = d.opt.gpuMemoryBudget;
    s.generation = d.generation;
    s.prefetchDepth = d.depth;
    s.ioQueue = d.ioQueue.size();
    s.computeQueue = d.computeQueue.size();
    s.running = d.running.size();
    s.loadSeconds = d.load.value;
    s.readSeconds = d.read.value;
    s.bakeSeconds = d.bake.value;
    s.playRate = d.rate.value;
    return s;
}

}  // namespace plume::cache
