// SPDX-License-Identifier: MIT
// The streaming cache against a synthetic source: budget, prefetch in every playing order,
// eviction order, cancellation, failures, the depth rule, shutdown. Also built with
// -fsanitize=thread (plume_stepcache_tsan_tests). No assertion depends on how long anything
// takes: tests order events with the source's gates and wait only with generous hang bounds.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <random>
#include <thread>

#include "SyntheticSource.h"
#include "plume/cache/StepCache.h"

using namespace plume;
using cache::CacheEvent;
using cache::PlayOrder;
using cache::StepCache;
using cache::StepCacheOptions;
using cache::StepState;
using cache::StepView;
using test::SyntheticSource;

namespace {

// A bound on waits that only a hang reaches; never a timing assertion.
constexpr std::chrono::milliseconds kHang{120000};

StepView play(StepCache& c, std::size_t step) {
    c.request(step);
    return c.waitFor(step, kHang);
}

/// Records the cache's own accounting at every insert, eviction and drop.
struct Ledger {
    std::mutex m;
    std::vector<CacheEvent> events;
    std::size_t overBudget = 0;

    std::function<void(const CacheEvent&)> observer() {
        return [this](const CacheEvent& e) {
            std::lock_guard lk(m);
            if (e.residentBytes > e.budgetBytes) ++overBudget;
            events.push_back(e);
        };
    }
    std::vector<std::size_t> steps(CacheEvent::Kind kind) {
        std::lock_guard lk(m);
        std::vector<std::size_t> out;
        for (const CacheEvent& e : events)
            if (e.kind == kind) out.push_back(e.step);
        return out;
    }
    std::size_t count(CacheEvent::Kind kind) { return steps(kind).size(); }
};

std::size_t countOf(const std::vector<std::size_t>& v, std::size_t x) {
    return std::size_t(std::count(v.begin(), v.end(), x));
}

/// Releases a deaf hold however the test ends, so the cache's destructor cannot wait for ever.
struct Release {
    SyntheticSource& src;
    std::size_t step;
    ~Release() { src.release(step); }
};

cache::Playback order(std::size_t first, std::size_t last, int direction = +1, bool loop = false,
                      bool pingPong = false, double rate = 30) {
    cache::Playback p;
    p.order = {first, last, loop, pingPong};
    p.direction = direction;
    p.stepsPerSecond = rate;
    return p;
}

}  // namespace

// ---- the playing order ----

TEST(PlayOrder, NextInEveryMode) {
    PlayOrder o{2, 5};
    int d = +1;
    EXPECT_EQ(o.next(3, d), 4u);
    EXPECT_EQ(o.next(5, d), std::nullopt);
    d = -1;
    EXPECT_EQ(o.next(3, d), 2u);
    EXPECT_EQ(o.next(2, d), std::nullopt);

    o.loop = true;
    d = +1;
    EXPECT_EQ(o.next(5, d), 2u);
    d = -1;
    EXPECT_EQ(o.next(2, d), 5u);
    EXPECT_EQ(d, -1);

    o.pingPong = true;
    d = +1;
    EXPECT_EQ(o.next(5, d), 4u);
    EXPECT_EQ(d, -1);
    EXPECT_EQ(o.next(2, d), 3u);
    EXPECT_EQ(d, +1);

    PlayOrder one{3, 3, true};
    d = +1;
    EXPECT_EQ(one.next(3, d), 3u);
    one.loop = false;
    EXPECT_EQ(one.next(3, d), std::nullopt);
}

TEST(PlayOrder, DistanceIsWhenNextFirstReachesTheStep) {
    // Walk next() from every playhead in every mode and compare first visits with distance().
    for (int mode = 0; mode < 3; ++mode)
        for (int dir : {+1, -1}) {
            PlayOrder o{3, 9, mode == 1, mode == 2};
            for (std::size_t p = o.first; p <= o.last; ++p) {
                std::vector<std::size_t> first(20, PlayOrder::kNever);
                first[p] = 0;
                int d = dir;
                std::size_t s = p;
                for (std::size_t k = 1; k < 3 * o.size(); ++k) {
                    const auto n = o.next(s, d);
                    if (!n) break;
                    s = *n;
                    if (first[s] == PlayOrder::kNever) first[s] = k;
                }
                for (std::size_t s2 = 0; s2 < 20; ++s2)
                    EXPECT_EQ(o.distance(p, dir, s2), first[s2])
                        << "mode " << mode << " dir " << dir << " p " << p << " s " << s2;
            }
        }
}

// ---- the depth rule ----

TEST(PrefetchDepth, FollowsLatencyAndRate) {
    cache::DepthInputs in;
    in.stepsPerSecond = 30;
    in.readSeconds = 0.001;
    in.bakeSeconds = 0.010;
    EXPECT_EQ(cache::prefetchDepth(in, 100), 2u);  // ceil(2 * 0.011 * 30) + 1
    in.bakeSeconds = 0.030;
    EXPECT_EQ(cache::prefetchDepth(in, 100), 3u);  // ceil(2 * 0.031 * 30) + 1
    in.computeThreads = 4;
    in.bakeSeconds = 0.100;  // one bake takes 3 steps' time, four in parallel keep up
    EXPECT_EQ(cache::prefetchDepth(in, 100), 8u);  // ceil(2 * 0.101 * 30) + 1
    EXPECT_EQ(cache::prefetchDepth(in, 5), 5u);    // never past the cap

    const std::size_t at30 = cache::prefetchDepth(in, 100);
    in.stepsPerSecond = 60;
    EXPECT_GT(cache::prefetchDepth(in, 100), at30);  // faster playback, deeper

    in.stepsPerSecond = 30;
    in.computeThreads = 1;
    EXPECT_EQ(cache::prefetchDepth(in, 40), 40u);  // cannot keep up: as far as the budget allows

    cache::DepthInputs warm;  // disk hits only: the bake time does not count
    warm.stepsPerSecond = 30;
    warm.hitFraction = 1;
    warm.loadSeconds = 0.005;
    warm.bakeSeconds = 10;
    EXPECT_EQ(cache::prefetchDepth(warm, 100), 2u);  // ceil(2 * 0.005 * 30) + 1
    warm.minLeadSeconds = 0.3;  // fast loads still keep 0.3 s of playback ahead
    EXPECT_EQ(cache::prefetchDepth(warm, 100), 9u);  // ceil(0.3 * 30)
    EXPECT_EQ(cache::prefetchDepth(warm, 4), 4u);    // within the cap (the budget)
}

// ---- configuration ----

TEST(StepCache, RejectsBadConfigurationAndSteps) {
    SyntheticSource src(10);
    StepCacheOptions o;
    o.memoryBudget = 0;
    EXPECT_THROW(StepCache(src, o), cache::StepCacheError);
    o.memoryBudget = 1 << 20;
    o.ioThreads = 0;
    EXPECT_THROW(StepCache(src, o), cache::StepCacheError);
    SyntheticSource empty(0);
    EXPECT_THROW(StepCache(empty, {}), cache::StepCacheError);

    StepCache c(src, {});
    EXPECT_THROW(c.request(10), cache::StepCacheError);
    EXPECT_THROW(c.setPlayback(order(3, 12)), cache::StepCacheError);
    c.setPlayback(order(3, 6));
    EXPECT_THROW(c.request(2), cache::StepCacheError);
    EXPECT_EQ(play(c, 3).state, StepView::State::Ready);
}

// ---- budget ----

TEST(StepCache, BudgetIsNeverExceeded) {
    SyntheticSource src(120);
    std::mt19937 rng(7);
    for (std::size_t i = 0; i < 120; ++i) src.setBytes(i, (40 + rng() % 80) << 10);
    Ledger ledger;
    StepCacheOptions o;
    o.memoryBudget = 600 << 10;
    o.ioThreads = 2;
    o.computeThreads = 2;
    o.observer = ledger.observer();
    {
        StepCache c(src, o);
        for (std::size_t i = 0; i < 60; ++i)
            EXPECT_EQ(play(c, i).state, StepView::State::Ready) << i;
        for (std::size_t i : {100, 10, 110, 11, 12, 13, 50, 49, 48})  // scrubs, and back
            EXPECT_EQ(play(c, i).state, StepView::State::Ready) << i;
        c.setPlayback(order(0, 119, -1));
        for (std::size_t i = 48; i > 30; --i) c.request(i);  // without waiting: a render loop
        ASSERT_TRUE(c.waitIdle(kHang));
        const auto s = c.stats();
        EXPECT_LE(s.peakResidentBytes, o.memoryBudget);
        EXPECT_LE(s.residentBytes, o.memoryBudget);
        EXPECT_GT(s.evictions, 0u);
        EXPECT_GT(s.peakResidentBytes, o.memoryBudget / 2);  // the budget is used, not shunned
    }
    EXPECT_EQ(ledger.overBudget, 0u);
    EXPECT_GT(ledger.count(CacheEvent::Kind::Insert), 60u);
}

TEST(StepCache, AStepLargerThanTheBudgetIsAClearError) {
    SyntheticSource src(50, 64 << 10);
    StepCacheOptions o;
    o.memoryBudget = 16 << 10;
    StepCache c(src, o);
    const StepView v = play(c, 0);
    ASSERT_EQ(v.state, StepView::State::Failed);
    EXPECT_EQ(v.failure, StepView::Failure::TooLarge);
    EXPECT_NE(v.error.find("more than the whole memory budget"), std::string::npos) << v.error;
    ASSERT_TRUE(c.waitIdle(kHang));
    const auto s = c.stats();
    EXPECT_EQ(s.prefetchDepth, 0u);  // no thrash: nothing more is fetched ahead
    EXPECT_EQ(s.residentBytes, 0u);
    EXPECT_LE(src.fetched().size(), 3u);  // at most what was queued before the size was known
    EXPECT_EQ(play(c, 0).failure, StepView::Failure::TooLarge);  // remembered, not refetched
    EXPECT_EQ(countOf(src.fetched(), 0), 1u);
}

// ---- prefetch in every playing order ----

TEST(StepCache, PrefetchedStepsAreHitsAfterWarmUp) {
    for (bool diskHits : {true, false}) {
        SyntheticSource src(30);
        src.setDiskHits(diskHits);
        StepCache c(src, {});
        EXPECT_EQ(c.request(0).state, StepView::State::Pending);  // cold: a miss
        ASSERT_EQ(c.waitFor(0, kHang).state, StepView::State::Ready);
        for (std::size_t i = 1; i < 30; ++i) {
            ASSERT_TRUE(c.waitIdle(kHang));  // the prefetch for step i was issued at step i - 1
            const StepView v = c.request(i);
            EXPECT_EQ(v.state, StepView::State::Ready) << "step " << i;
            EXPECT_EQ(v.fromDisk, diskHits);
        }
        const auto s = c.stats();
        EXPECT_EQ(s.misses, 1u);
        EXPECT_EQ(s.hits, 29u);
        EXPECT_EQ(diskHits ? s.loads : s.bakes, 30u);
        EXPECT_GE(s.prefetchDepth, 1u);
        const auto f = src.fetched();  // each step once, in playing order
        ASSERT_EQ(f.size(), 30u);
        for (std::size_t i = 0; i < 30; ++i) EXPECT_EQ(f[i], i);
    }
}

TEST(StepCache, BackwardPlaybackPrefetchesBehindThePlayhead) {
    SyntheticSource src(40);
    StepCache c(src, {});
    c.setPlayback(order(0, 39, -1));
    ASSERT_EQ(play(c, 30).state, StepView::State::Ready);
    for (std::size_t i = 29; i >= 20; --i) {
        ASSERT_TRUE(c.waitIdle(kHang));
        EXPECT_EQ(c.request(i).state, StepView::State::Ready) << i;
    }
    const auto f = src.fetched();  // one I/O thread: strictly in playing order, never ahead of 30
    ASSERT_GE(f.size(), 11u);
    EXPECT_EQ(f.front(), 30u);
    for (std::size_t k = 1; k < f.size(); ++k) EXPECT_EQ(f[k], f[k - 1] - 1);
}

TEST(StepCache, LoopPrefetchWrapsAround) {
    SyntheticSource src(10);
    StepCache c(src, {});
    c.setPlayback(order(0, 9, +1, /*loop=*/true));
    ASSERT_EQ(play(c, 8).state, StepView::State::Ready);
    ASSERT_TRUE(c.waitIdle(kHang));
    EXPECT_EQ(c.request(9).state, StepView::State::Ready);
    ASSERT_TRUE(c.waitIdle(kHang));
    EXPECT_EQ(c.state(0), StepState::Ready);  // fetched before the wrap
    const StepView v = c.request(0);
    EXPECT_EQ(v.state, StepView::State::Ready);
    EXPECT_EQ(c.stats().misses, 1u);  // only the first request
}

TEST(StepCache, PingPongPrefetchTurnsAtTheEnds) {
    SyntheticSource src(10);
    StepCache c(src, {});
    c.setPlayback(order(0, 9, +1, false, /*pingPong=*/true));
    ASSERT_EQ(play(c, 9).state, StepView::State::Ready);
    ASSERT_TRUE(c.waitIdle(kHang));
    EXPECT_EQ(c.state(8), StepState::Ready);  // after 9 comes 8
    EXPECT_EQ(c.request(8).state, StepView::State::Ready);
    EXPECT_EQ(c.playback().direction, -1);  // the playhead turned
    for (std::size_t i = 7;; --i) {
        ASSERT_TRUE(c.waitIdle(kHang));
        EXPECT_EQ(c.request(i).state, StepView::State::Ready) << i;
        if (i == 0) break;
    }
    ASSERT_TRUE(c.waitIdle(kHang));
    EXPECT_EQ(c.request(1).state, StepView::State::Ready);
    EXPECT_EQ(c.playback().direction, +1);
    EXPECT_EQ(c.stats().misses, 1u);
    for (std::size_t s = 0; s < 10; ++s) EXPECT_EQ(countOf(src.fetched(), s), 1u) << s;
}

// ---- scrubbing and cancellation ----

TEST(StepCache, ScrubbingCancelsStaleWork) {
    SyntheticSource src(100);
    StepCacheOptions o;
    o.initialDepth = 3;
    StepCache c(src, o);
    src.hold(0);
    EXPECT_EQ(c.request(0).state, StepView::State::Pending);
    ASSERT_TRUE(src.waitFetchStarted(0));
    EXPECT_EQ(c.state(0), StepState::Loading);
    EXPECT_EQ(c.state(1), StepState::Queued);
    const auto before = c.stats();

    ASSERT_EQ(play(c, 50).state, StepView::State::Ready);  // the scrub
    ASSERT_TRUE(c.waitIdle(kHang));
    const auto after = c.stats();
    EXPECT_EQ(after.generation, before.generation + 1);
    EXPECT_GE(after.cancelled, 4u);  // 1, 2, 3 queued, 0 running
    const auto f = src.fetched();
    for (std::size_t s : {1, 2, 3})
        EXPECT_EQ(countOf(f, s), 0u) << "stale step " << s << " fetched";
    EXPECT_EQ(src.cancelSeen(),
              std::vector<std::size_t>{0});    // the running fetch was asked to stop
    EXPECT_EQ(c.state(0), StepState::Absent);  // cancelled is not failed
    EXPECT_EQ(c.state(51), StepState::Ready);  // prefetch follows the new playhead

    src.release(0);  // scrubbing back fetches it again
    EXPECT_EQ(play(c, 0).state, StepView::State::Ready);
    EXPECT_EQ(countOf(src.fetched(), 0), 2u);
}

TEST(StepCache, StaleReadsAreNotBaked) {
    SyntheticSource src(100);
    StepCacheOptions o;
    o.ioThreads = 2;  // one stays free while the other is stuck in step 1's read
    StepCache c(src, o);
    const Release guard{src, 1};  // destroyed before the cache
    src.holdDeaf(1);              // a read that cannot be interrupted
    ASSERT_EQ(play(c, 0).state, StepView::State::Ready);
    ASSERT_TRUE(src.waitFetchStarted(1));
    ASSERT_EQ(play(c, 60).state, StepView::State::Ready);  // scrub while step 1 is read
    src.release(1);
    ASSERT_TRUE(c.waitIdle(kHang));
    EXPECT_EQ(countOf(src.baked(), 1), 0u);  // the read came back stale: no bake for it
    EXPECT_EQ(c.state(1), StepState::Absent);
    EXPECT_GE(c.stats().cancelled, 1u);
}

TEST(StepCache, PendingShowsTheNearestReadyStep) {
    SyntheticSource src(20);
    StepCacheOptions o;
    o.prefetch = false;
    StepCache c(src, o);
    for (std::size_t i = 0; i < 4; ++i) ASSERT_EQ(play(c, i).state, StepView::State::Ready);
    src.hold(10);
    const StepView v = c.request(10);
    EXPECT_EQ(v.state, StepView::State::Pending);
    ASSERT_TRUE(v.data);
    EXPECT_EQ(v.shown, 3u);
    EXPECT_EQ(v.data->meta.step, 3);
    src.release(10);
    EXPECT_EQ(c.waitFor(10, kHang).state, StepView::State::Ready);
    EXPECT_EQ(src.fetched().size(), 5u);  // no prefetch: only what was asked for
}

// ---- eviction ----

TEST(StepCache, EvictsByDistanceInPlayingOrderNotRecency) {
    const std::size_t step = SyntheticSource::stepBytes(64 << 10);
    {  // forward: the steps behind the playhead go first, the farthest behind first
        SyntheticSource src(10);
        Ledger ledger;
        StepCacheOptions o;
        o.prefetch = false;
        o.memoryBudget = 4 * step;
        o.observer = ledger.observer();
        StepCache c(src, o);
        for (std::size_t i = 0; i < 6; ++i) ASSERT_EQ(play(c, i).state, StepView::State::Ready);
        EXPECT_EQ(ledger.steps(CacheEvent::Kind::Evict), (std::vector<std::size_t>{0, 1}));
    }
    {  // looping: step 3, the most recently used, is the farthest in playing order from 4
        SyntheticSource src(10);
        Ledger ledger;
        StepCacheOptions o;
        o.prefetch = false;
        o.memoryBudget = 4 * step;
        o.observer = ledger.observer();
        StepCache c(src, o);
        c.setPlayback(order(0, 9, +1, /*loop=*/true));
        for (std::size_t i = 0; i < 6; ++i) ASSERT_EQ(play(c, i).state, StepView::State::Ready);
        EXPECT_EQ(ledger.steps(CacheEvent::Kind::Evict), (std::vector<std::size_t>{3, 4}));
        EXPECT_EQ(c.state(0), StepState::Ready);  // the next after the wrap stays
    }
    {  // a step farther than everything resident is dropped, not admitted by evicting nearer ones
        SyntheticSource src(10);
        src.setDiskHits(true);
        Ledger ledger;
        StepCacheOptions o;
        o.memoryBudget = 2 * step;
        o.initialDepth = 1;
        o.ioThreads = 2;
        o.observer = ledger.observer();
        StepCache c(src, o);
        const Release guard{src, 5};  // destroyed before the cache
        src.holdDeaf(5);              // prefetched after 4, arrives only after the scrub below
        ASSERT_EQ(play(c, 4).state, StepView::State::Ready);
        ASSERT_TRUE(src.waitFetchStarted(5));
        ASSERT_EQ(play(c, 0).state, StepView::State::Ready);           // scrub back
        ASSERT_EQ(c.waitFor(1, kHang).state, StepView::State::Ready);  // 0 and 1 fill the budget
        src.release(5);
        ASSERT_TRUE(c.waitIdle(kHang));
        EXPECT_EQ(ledger.steps(CacheEvent::Kind::Drop), std::vector<std::size_t>{5});
        EXPECT_EQ(ledger.steps(CacheEvent::Kind::Evict), std::vector<std::size_t>{4});
        EXPECT_EQ(c.state(0), StepState::Ready);
        EXPECT_EQ(c.state(1), StepState::Ready);
        EXPECT_EQ(c.state(5), StepState::Absent);
        EXPECT_EQ(ledger.overBudget, 0u);
    }
}

TEST(StepCache, ReadyStepsStayValidAfterEviction) {
    const std::size_t step = SyntheticSource::stepBytes(64 << 10);
    SyntheticSource src(10);
    StepCacheOptions o;
    o.prefetch = false;
    o.memoryBudget = 2 * step;
    StepCache c(src, o);
    const std::shared_ptr<const cache::BakedStep> held = play(c, 0).data;
    ASSERT_TRUE(held);
    for (std::size_t i = 1; i < 5; ++i) play(c, i);
    EXPECT_EQ(c.state(0), StepState::Absent);
    EXPECT_EQ(held->meta.step, 0);  // the renderer's reference keeps it alive
    EXPECT_EQ(held->bytes(), step);
}

// ---- the depth follows the measured times ----

TEST(StepCache, PrefetchDepthGrowsWithASlowBaker) {
    SyntheticSource src(100);
    src.setBakeDelay(std::chrono::milliseconds(100));  // three steps' time at 30 steps/s
    StepCacheOptions o;
    o.computeThreads = 4;  // enough to keep up once deep enough
    o.memoryBudget = 64 * SyntheticSource::stepBytes(64 << 10);
    StepCache c(src, o);
    c.setPlayback(order(0, 99, +1, false, false, 30));
    EXPECT_EQ(c.stats().prefetchDepth, o.initialDepth);
    ASSERT_EQ(play(c, 0).state, StepView::State::Ready);
    // A bake measured at >= 0.1 s needs ceil(2 * 0.1 * 30) + 1 = 7 steps ahead, or more.
    const auto s = c.stats();
    EXPECT_GE(s.bakeSeconds, 0.1);
    EXPECT_GE(s.prefetchDepth, 7u);
    ASSERT_TRUE(c.waitIdle(kHang));
    EXPECT_EQ(c.state(7), StepState::Ready);  // and the window really reaches that far
}

// ---- failures ----

TEST(StepCache, AFailedStepIsAnErrorForThatStepAndPlaybackGoesOn) {
    SyntheticSource src(10);
    src.failFetch(3, "step 3: malformed");
    src.failBake(5, "step 5: bake failed");
    StepCache c(src, {});
    for (std::size_t i = 0; i < 8; ++i) {
        const StepView v = play(c, i);
        if (i == 3 || i == 5) {
            EXPECT_EQ(v.state, StepView::State::Failed) << i;
            EXPECT_EQ(v.failure, StepView::Failure::Source);
            EXPECT_NE(v.error.find("step " + std::to_string(i)), std::string::npos) << v.error;
            EXPECT_EQ(c.state(i), StepState::Failed);
        } else {
            EXPECT_EQ(v.state, StepView::State::Ready) << i;
        }
    }
    EXPECT_EQ(c.stats().failures, 2u);
    EXPECT_EQ(play(c, 3).state, StepView::State::Failed);  // remembered: not read again
    EXPECT_EQ(countOf(src.fetched(), 3), 1u);
    c.clearFailures();  // a retry reads it again
    EXPECT_EQ(play(c, 3).state, StepView::State::Failed);
    EXPECT_EQ(countOf(src.fetched(), 3), 2u);
    const auto w = c.takeWarnings();
    EXPECT_FALSE(w.empty());  // the source's warnings come through
    EXPECT_TRUE(c.takeWarnings().empty());
}

// ---- shutdown ----

TEST(StepCache, ShutdownIsPromptWhileAFetchIsHeld) {
    SyntheticSource src(100);
    src.hold(0);
    {
        StepCacheOptions o;
        o.initialDepth = 10;
        StepCache c(src, o);
        c.request(0);
        ASSERT_TRUE(src.waitFetchStarted(0));
    }  // the destructor asks the running fetch to stop and drops the queue
    EXPECT_EQ(src.cancelSeen(), std::vector<std::size_t>{0});
    EXPECT_EQ(src.fetched(), std::vector<std::size_t>{0});  // nothing queued was started
}

TEST(StepCache, ShutdownIsPromptWhileABakeIsRunning) {
    SyntheticSource src(100);
    src.holdBakes();
    {
        StepCacheOptions o;
        o.ioThreads = 2;
        o.computeThreads = 2;
        // Only step 0: with prefetch, steps 1 and 2 could be fetched first and take both compute
        // threads in held bakes, so step 0's bake would never start (seen once under TSan in CI).
        o.prefetch = false;
        StepCache c(src, o);
        c.request(0);
        ASSERT_TRUE(src.waitBakeStarted(0));
    }
    const auto seen = src.cancelSeen();
    EXPECT_EQ(countOf(seen, 0), 1u);
}

// ---- everything at once (what the thread sanitizer build is for) ----

TEST(StepCache, ManyThreadsPlayingScrubbingAndPolling) {
    SyntheticSource src(200);
    std::mt19937 rng(11);
    for (std::size_t i = 0; i < 200; ++i) src.setBytes(i, (16 + rng() % 80) << 10);
    src.failFetch(17, "bad 17");
    src.failBake(33, "bad 33");
    Ledger ledger;
    StepCacheOptions o;
    o.memoryBudget = 1 << 20;
    o.ioThreads = 2;
    o.computeThreads = 2;
    o.initialDepth = 6;
    o.observer = ledger.observer();
    StepCache c(src, o);
    std::atomic<bool> done{false};
    std::thread ui([&] {  // a UI thread drawing the timeline and the stats panel
        while (!done.load()) {
            for (std::size_t s = 0; s < 200; s += 7) (void)c.state(s);
            (void)c.stats();
            (void)c.takeWarnings();
            std::this_thread::yield();
        }
    });
    std::size_t p = 0;
    for (int k = 0; k < 3000; ++k) {
        const unsigned r = rng() % 100;
        if (r < 80) {
            int dir = c.playback().direction;
            const auto n = c.playback().order.next(p, dir);
            p = n ? *n : 0;
        } else if (r < 92) {
            p = rng() % 200;
        } else if (r < 97) {
            c.setPlayback(order(0, 199, (rng() % 2) ? +1 : -1, rng() % 2, rng() % 3 == 0, 30));
        } else {
            c.waitFor(p, kHang);
        }
        const StepView v = c.request(p);
        if (v.state == StepView::State::Ready) {
            ASSERT_EQ(v.data->meta.step, std::int64_t(p));
        }
    }
    ASSERT_TRUE(c.waitIdle(kHang));
    done = true;
    ui.join();
    EXPECT_EQ(ledger.overBudget, 0u);
    EXPECT_LE(c.stats().peakResidentBytes, o.memoryBudget);
    EXPECT_LE(src.maxConcurrentFetches(), 2);
}
