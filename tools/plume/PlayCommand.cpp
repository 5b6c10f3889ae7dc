// SPDX-License-Identifier: MIT
// plume play --headless: plays a sequence through the streaming cache at a target rate without
// a window, as the viewer will (request each step when it is due; if it is not ready, that is a
// stall: the viewer shows the nearest ready step meanwhile, the harness waits and measures).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "BakeFlags.h"
#include "Commands.h"
#include "StepRange.h"
#include "plume/Bytes.h"
#include "plume/Error.h"
#include "plume/ProcessMemory.h"
#include "plume/cache/DensityReference.h"
#include "plume/cache/StepBakerSource.h"
#include "plume/cache/StepCache.h"
#include "plume/cache/Workspace.h"

namespace plume::cli {

namespace {

using Clock = std::chrono::steady_clock;

double ms(Clock::duration d) {
    return std::chrono::duration<double, std::milli>(d).count();
}

std::size_t peakRss() {
    return plume::peakResidentBytes();
}

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    // Nearest rank: the smallest value with at least a fraction q of them at or below it.
    const double rank = std::ceil(q * double(v.size()));
    return v[rank < 1 ? 0 : std::min(v.size(), std::size_t(rank)) - 1];
}

std::string mib(double bytes) {
    return plume::formatMiB(bytes);
}

struct PlayArgs {
    std::string file, demo, steps, memory = "512MiB", gpuMemory = "0";
    double fps = 30;
    std::optional<std::size_t> frames;
    unsigned ioThreads = 2;
    bool headless = false, loop = false, pingPong = false, backward = false, noPrefetch = false;
    bool preload = false, stats = false, gradient = false;
    BakeFlags bake;
    DatasetFlags dataset;
};

void addPlayFlags(CLI::App& cmd, PlayArgs& a) {
    cmd.add_option("FILE", a.file, "Particle file (or folder / pattern of a series)");
    cmd.add_option("--demo", a.demo,
                   "Play a built-in demo (karman, jet, dambreak) instead of a file");
    cmd.add_flag("--headless", a.headless,
                 "No window: play at the target rate and measure (required: plume view --play "
                 "plays in a window)");
    cmd.add_option("--fps", a.fps, "Target playback rate in steps per second")
        ->capture_default_str();
    cmd.add_option("--memory", a.memory,
                   "Memory budget for baked steps, e.g. 512MiB, 2GiB (a hard ceiling)")
        ->capture_default_str();
    cmd.add_option("--gpu-memory", a.gpuMemory,
                   "GPU budget for uploaded steps (reported only: nothing is uploaded headless; 0 "
                   "= unused)")
        ->capture_default_str();
    cmd.add_option("--steps", a.steps,
                   "Steps to play: i, a:b (inclusive), a: or :b (default: all)");
    cmd.add_option("--frames", a.frames,
                   "Steps to show in all (default: the range once; twice with --loop, there and "
                   "back with --pingpong)");
    cmd.add_flag("--loop", a.loop, "After the last step comes the first");
    cmd.add_flag("--pingpong", a.pingPong, "Reverse at either end");
    cmd.add_flag("--backward", a.backward, "Play from the last step to the first");
    cmd.add_flag("--no-prefetch", a.noPrefetch, "Fetch only the step asked for (the baseline)");
    cmd.add_flag("--preload", a.preload,
                 "Load every step into memory before playing (the all-in-memory baseline; --memory "
                 "must hold the "
                 "whole range)");
    cmd.add_option("--io-threads", a.ioThreads,
                   "Threads loading .vdb entries (HDF5 reads are one at a time regardless)")
        ->capture_default_str();
    cmd.add_flag("--gradient", a.gradient,
                 "Bake and load the gradient too (eq. 2; with --volume-format vdb)");
    cmd.add_flag("--stats", a.stats,
                 "Print a line per step: stall or on time, latency, cache state");
    a.bake.add(cmd);
    a.dataset.add(cmd);
}

/// Malformed or contradictory flags, before any file is opened.
void checkPlayFlags(const PlayArgs& a) {
    if (!a.headless)
        throw plume::UsageError(
            "plume play needs --headless: it is the player that plays without a window and "
            "measures (stalls, latency, memory); to watch a sequence play, run plume view FILE "
            "--play");
    if (!(a.fps > 0) || !std::isfinite(a.fps)) throw plume::Error("--fps must be positive");
    if (a.loop && a.pingPong) throw plume::UsageError("--loop and --pingpong exclude each other");
    if (a.ioThreads == 0 || a.ioThreads > 64) throw plume::Error("--io-threads must be 1..64");
}

constexpr auto kPatience = std::chrono::minutes(10);  // a step that takes longer is a hang

void drainWarnings(cache::StepCache& cache) {
    for (const std::string& w : cache.takeWarnings())
        std::fprintf(stderr, "warning: %s\n", w.c_str());
}

void refuseTooLarge(const cache::StepView& v) {
    if (v.failure == cache::StepView::Failure::TooLarge)
        throw plume::Error(v.error + ": raise --memory (the budget must hold at least one step)");
}

/// --preload: every step of the range in memory before playing (the all-in-memory baseline).
void preloadRange(cache::StepCache& cache, const cache::Playback& pb, const StepRange& range,
                  bool backward) {
    const auto t0 = Clock::now();
    const std::size_t n = range.size();
    int dir = pb.direction;
    std::size_t s = backward ? range.last : range.first;
    for (std::size_t k = 0; k < n; ++k) {
        cache.request(s);
        const cache::StepView v = cache.waitFor(s, kPatience);
        refuseTooLarge(v);
        if (v.state == cache::StepView::State::Failed)
            std::fprintf(stderr, "plume play: step %zu: %s\n", s, v.error.c_str());
        const auto next = pb.order.next(s, dir);
        if (!next) break;
        s = *next;
    }
    cache.waitIdle(kPatience);
    drainWarnings(cache);
    const auto st = cache.stats();
    std::printf("preloaded %zu steps (%s MiB resident) in %.2f s\n", st.residentSteps,
                mib(double(st.residentBytes)).c_str(),
                std::chrono::duration<double>(Clock::now() - t0).count());
    if (st.residentSteps < n)
        throw plume::Error("--preload: the budget holds only " + std::to_string(st.residentSteps) +
                           " of the " + std::to_string(n) + " steps; raise --memory");
}

/// What the play loop measured.
struct PlayTally {
    std::vector<double> latencies;
    std::vector<std::size_t> stepBytes;  // of each step shown: what the whole range needs
    std::size_t stalls = 0, stallsAfterFirst = 0, errors = 0, shown = 0, lateWakeups = 0;
    double wall = 0;
};

void printFrameLine(cache::StepCache& cache, std::size_t k, std::size_t step, bool failed,
                    bool stall, double latency, const cache::StepView& v,
                    const std::string& meanwhile) {
    const auto st = cache.stats();
    char resident[48];
    std::snprintf(resident, sizeof resident, "%s/%s", mib(double(st.residentBytes)).c_str(),
                  mib(double(st.budgetBytes)).c_str());
    std::printf("%6zu %6zu %-7s %10.2f %-6s %6s %18s %6zu %6zu %6zu\n", k, step,
                failed  ? "error"
                : stall ? "stall"
                        : "ontime",
                latency,
                failed       ? "-"
                : v.fromDisk ? "disk"
                             : "baked",
                meanwhile.c_str(), resident, st.residentSteps, st.prefetchDepth,
                st.ioQueue + st.computeQueue);
}

/// Asks for each step when it is due; a step not ready is a stall, waited for and measured.
PlayTally playFrames(cache::StepCache& cache, cache::DensityReference& reference,
                     const cache::Playback& pb, const StepRange& range, std::size_t frames,
                     const PlayArgs& a) {
    if (a.stats)
        std::printf("%6s %6s %-7s %10s %-6s %6s %18s %6s %6s %6s\n", "frame", "step", "state",
                    "latency ms", "from", "shown", "resident MiB", "steps", "depth", "queue");
    PlayTally t;
    t.stepBytes.assign(range.size(), 0);
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / a.fps));
    int dir = pb.direction;
    std::size_t step = a.backward ? range.last : range.first;
    const auto start = Clock::now();
    auto due = start;
    for (std::size_t k = 0; k < frames; ++k) {
        std::this_thread::sleep_until(due);
        const auto asked = Clock::now();  // later than `due` when this thread woke late
        cache::StepView v = cache.request(step);
        const bool stall = v.state == cache::StepView::State::Pending;
        std::string meanwhile = "-";
        if (stall) {
            if (v.data) meanwhile = std::to_string(v.shown);
            v = cache.waitFor(step, kPatience);
            if (v.state == cache::StepView::State::Pending)
                throw plume::Error("step " + std::to_string(step) +
                                   " was not ready after 10 minutes");
        }
        const auto ready = Clock::now();
        refuseTooLarge(v);
        const double latency = ms(ready - asked);
        if (!stall && ready - due > period)
            ++t.lateWakeups;  // this thread woke late: not the cache
        const bool failed = v.state == cache::StepView::State::Failed;
        if (failed) {
            ++t.errors;
            std::fprintf(stderr, "plume play: step %zu: %s\n", step, v.error.c_str());
        } else {
            ++t.shown;
            t.latencies.push_back(latency);
            reference.noteStep(v.data->meta.maxDensity);
            t.stepBytes[step - range.first] = v.data->bytes();
            if (stall) ++t.stalls, t.stallsAfterFirst += k > 0;
        }
        drainWarnings(cache);
        if (a.stats) printFrameLine(cache, k, step, failed, stall, latency, v, meanwhile);
        // A stalled step is shown when it arrives; the next is due a period after that.
        due = (stall ? ready : due) + period;
        const auto next = pb.order.next(step, dir);
        if (!next) break;
        step = *next;
    }
    t.wall = std::chrono::duration<double>(Clock::now() - start).count();
    return t;
}

void printPlayReport(const PlayTally& t, const cache::StepCacheStats& st,
                     const cache::StepCacheStats& before, std::size_t budget, double fps) {
    const std::size_t played = t.shown + t.errors;
    std::printf("played %zu steps in %.2f s (%.2f steps/s; target %g)\n", played, t.wall,
                double(played) / std::max(t.wall, 1e-9), fps);
    std::printf("  stalls   %zu of %zu (%.1f %%); %zu after the first step\n", t.stalls, t.shown,
                100.0 * double(t.stalls) / double(std::max<std::size_t>(t.shown, 1)),
                t.stallsAfterFirst);
    std::printf(
        "  latency  p50 %.2f ms, p99 %.2f ms, max %.2f ms (ready time minus request time)\n",
        percentile(t.latencies, 0.5), percentile(t.latencies, 0.99), percentile(t.latencies, 1.0));
    if (t.lateWakeups)
        std::printf(
            "  late     %zu steps asked for more than a period late (this process was not "
            "scheduled in time: "
            "a loaded machine)\n",
            t.lateWakeups);
    if (t.errors) std::printf("  errors   %zu steps could not be shown\n", t.errors);
    auto count = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
    std::printf(
        "  cache    peak %s MiB of %s MiB; %llu hits, %llu misses, %llu evictions, %llu cancelled, "
        "%llu dropped\n",
        mib(double(st.peakResidentBytes)).c_str(), mib(double(st.budgetBytes)).c_str(),
        count(st.hits - before.hits), count(st.misses - before.misses), count(st.evictions),
        count(st.cancelled), count(st.dropped));
    std::printf(
        "  work     %llu loaded from disk (%.1f ms each), %llu baked (read %.1f ms + bake %.1f "
        "ms); prefetch depth "
        "%zu; largest step %s MiB\n",
        count(st.loads), st.loadSeconds * 1e3, count(st.bakes), st.readSeconds * 1e3,
        st.bakeSeconds * 1e3, st.prefetchDepth, mib(double(st.largestStepBytes)).c_str());
    std::size_t total = 0, distinct = 0;
    for (std::size_t b : t.stepBytes) total += b, distinct += b > 0;
    std::printf(
        "  steps    %s MiB each on average; %s MiB for the %zu distinct steps shown (budget %.0f "
        "%% of it)\n",
        mib(double(total) / double(std::max<std::size_t>(distinct, 1))).c_str(),
        mib(double(total)).c_str(), distinct, total ? 100.0 * double(budget) / double(total) : 0.0);
    std::printf("  gpu      %s\n",
                st.gpuBudgetBytes
                    ? ("budget " + mib(double(st.gpuBudgetBytes)) + " MiB, 0 used").c_str()
                    : "unused");
    std::printf("  memory   peak RSS %s MiB\n", mib(double(peakRss())).c_str());
}

void runPlay(const PlayArgs& a, int& exitCode) {
    checkPlayFlags(a);
    const std::size_t budget = byteSizeFlag("--memory", a.memory);
    const std::size_t gpuBudget = byteSizeFlag("--gpu-memory", a.gpuMemory);
    if (budget == 0) throw plume::Error("--memory must be more than 0 bytes");

    const ingest::BakePlanOptions planOptions = a.bake.planOptions(budget);
    const std::string file = a.bake.inputPath(a.file, a.demo);
    cache::Workspace ws(a.bake.workspace(file, a.dataset.options(), double(budget)));
    const ingest::Dataset& ds = ws.dataset();
    const StepRange range = parseStepRange(a.steps, ds.stepCount());
    ws.plan(planOptions);
    a.bake.checkGradient(a.gradient);
    const cache::ProductRequest products{.gradient = a.gradient, .bricks = a.bake.bricks()};
    const std::unique_ptr<cache::StepBakerSource> source = ws.source(products);

    cache::StepCacheOptions co;
    co.memoryBudget = budget;
    co.gpuMemoryBudget = gpuBudget;
    co.ioThreads = a.ioThreads;
    co.computeThreads = 1;  // the bake uses every core itself (TBB) or the one OpenCL queue
    co.prefetch = !a.noPrefetch;
    cache::StepCache cache(*source, co);
    cache::Playback pb;
    pb.order = {range.first, range.last, a.loop, a.pingPong};
    pb.direction = a.backward ? -1 : +1;
    pb.stepsPerSecond = a.fps;
    cache.setPlayback(pb);

    cache::DensityReference reference;
    if (const auto all = ws.allStepsMax()) reference.setAllSteps(*all);
    reference.setPlaying(true);

    const std::size_t n = range.size();
    const std::size_t frames = a.frames     ? *a.frames
                               : a.loop     ? 2 * n
                               : a.pingPong ? std::max<std::size_t>(2 * n - 1, 1)
                                            : n;
    std::printf("plume play: %s (%s, %zu steps; playing %zu..%zu %s%s, %zu frames at %g steps/s)\n",
                file.c_str(), ds.layout().c_str(), ds.stepCount(), range.first, range.last,
                a.backward ? "backward" : "forward",
                a.loop       ? ", looping"
                : a.pingPong ? ", ping-pong"
                             : "",
                frames, a.fps);
    for (const std::string& line : ws.header(products)) std::printf("%s\n", line.c_str());
    std::printf("  memory   budget %s MiB; prefetch %s; %u I/O threads, 1 bake thread\n",
                mib(double(budget)).c_str(), a.noPrefetch ? "off" : "on", a.ioThreads);
    if (gpuBudget)
        std::printf("  gpu      budget %s MiB (headless: nothing uploaded, 0 used)\n",
                    mib(double(gpuBudget)).c_str());
    else
        std::printf("  gpu      budget unused (headless)\n");
    printWarnings(ws.warnings());
    std::fflush(stdout);

    if (a.preload) preloadRange(cache, pb, range, a.backward);
    const cache::StepCacheStats before =
        cache.stats();  // the play phase's counts, not the preload's
    const PlayTally t = playFrames(cache, reference, pb, range, frames, a);
    const double refInUse = reference.value();
    const auto refSource = reference.source();
    reference.setPlaying(false);
    printPlayReport(t, cache.stats(), before, budget, a.fps);
    std::printf("  rho ref  %.6g (%s; frozen while playing), %.6g on pause\n", refInUse,
                cache::sourceName(refSource), reference.value());
    exitCode = t.errors ? 1 : 0;
}

}  // namespace

void addPlayCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<PlayArgs>();
    CLI::App* cmd = app.add_subcommand(
        "play", "Play a sequence through the memory-budgeted streaming cache and report stalls");
    addPlayFlags(*cmd, *args);
    cmd->callback([args, &exitCode] { runPlay(*args, exitCode); });
}

}  // namespace plume::cli
