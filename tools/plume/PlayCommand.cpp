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
#include "plume/Error.h"
#include "plume/cache/DensityReference.h"
#include "plume/cache/StepBakerSource.h"
#include "plume/cache/StepCache.h"

namespace plume::cli {

namespace {

using Clock = std::chrono::steady_clock;

double ms(Clock::duration d) {
    return std::chrono::duration<double, std::milli>(d).count();
}

/// Peak resident set of this process (VmHWM), 0 when /proc is not there.
std::size_t peakRss() {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::size_t(std::stoull(line.substr(6))) * 1024;
    return 0;
}

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    // Nearest rank: the smallest value with at least a fraction q of them at or below it.
    const double rank = std::ceil(q * double(v.size()));
    return v[rank < 1 ? 0 : std::min(v.size(), std::size_t(rank)) - 1];
}

std::string mib(double bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", bytes / double(1 << 20));
    return buf;
}

}  // namespace

void addPlayCommand(CLI::App& app, int& exitCode) {
    struct Args {
        std::string file, steps, memory = "512MiB", gpuMemory = "0";
        double fps = 30;
        std::optional<std::size_t> frames;
        unsigned ioThreads = 2;
        bool headless = false, loop = false, pingPong = false, backward = false, noPrefetch = false;
        bool preload = false, stats = false, gradient = false;
        BakeFlags bake;
        DatasetFlags dataset;
    };
    auto args = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand(
        "play", "Play a sequence through the memory-budgeted streaming cache and report stalls");
    cmd->add_option("FILE", args->file, "Particle file (or folder / pattern of a series)")
        ->required();
    cmd->add_flag("--headless", args->headless,
                  "No window: play at the target rate and measure (the only mode yet)");
    cmd->add_option("--fps", args->fps, "Target playback rate in steps per second")
        ->capture_default_str();
    cmd->add_option("--memory", args->memory,
                    "Memory budget for baked steps, e.g. 512MiB, 2GiB (a hard ceiling)")
        ->capture_default_str();
    cmd->add_option("--gpu-memory", args->gpuMemory,
                    "GPU budget for uploaded steps (reported only: nothing is uploaded headless; 0 "
                    "= unused)")
        ->capture_default_str();
    cmd->add_option("--steps", args->steps,
                    "Steps to play: i, a:b (inclusive), a: or :b (default: all)");
    cmd->add_option(
        "--frames", args->frames,
        "Steps to show in all (default: the range once; twice with --loop, there and back "
        "with --pingpong)");
    cmd->add_flag("--loop", args->loop, "After the last step comes the first");
    cmd->add_flag("--pingpong", args->pingPong, "Reverse at either end");
    cmd->add_flag("--backward", args->backward, "Play from the last step to the first");
    cmd->add_flag("--no-prefetch", args->noPrefetch,
                  "Fetch only the step asked for (the baseline)");
    cmd->add_flag(
        "--preload", args->preload,
        "Load every step into memory before playing (the all-in-memory baseline; --memory "
        "must hold the whole range)");
    cmd->add_option("--io-threads", args->ioThreads,
                    "Threads loading .vdb entries (HDF5 reads are one at a time regardless)")
        ->capture_default_str();
    cmd->add_flag("--gradient", args->gradient, "Bake and load the gradient too (eq. 2)");
    cmd->add_flag("--stats", args->stats,
                  "Print a line per step: stall or on time, latency, cache state");
    args->bake.add(*cmd);
    args->dataset.add(*cmd);

    cmd->callback([args, &exitCode] {
        if (!args->headless)
            throw plume::UsageError(
                "plume play needs --headless for now: the windowed viewer comes with "
                "plume view (`plume render` draws pictures of steps)");
        if (!(args->fps > 0) || !std::isfinite(args->fps))
            throw plume::Error("--fps must be positive");
        if (args->loop && args->pingPong)
            throw plume::UsageError("--loop and --pingpong exclude each other");
        if (args->ioThreads == 0 || args->ioThreads > 64)
            throw plume::Error("--io-threads must be 1..64");
        const std::size_t budget = byteSizeFlag("--memory", args->memory);
        const std::size_t gpuBudget = byteSizeFlag("--gpu-memory", args->gpuMemory);
        if (budget == 0) throw plume::Error("--memory must be more than 0 bytes");

        const ingest::BakePlanOptions planOptions = args->bake.planOptions(budget);
        const ingest::Dataset ds = ingest::Dataset::open(args->file, args->dataset.options());
        const StepRange range = parseStepRange(args->steps, ds.stepCount());
        ingest::requireReadableStep(ds);  // else "no step has particles" hides why
        const ingest::BakePlan plan = ingest::planBake(ds, planOptions);
        cache::DiskCache disk(args->bake.cacheRoot());
        cache::StepBakerOptions bo;
        bo.gradient = args->gradient;
        bo.backend = args->bake.backendChoice();
        std::string why;
        const kernels::Backend resolved = kernels::resolveBackend(bo.backend, &why);
        cache::StepBakerSource source(ds, plan, bo, &disk);
        const cache::DensityParams params = source.baker().params();

        cache::StepCacheOptions co;
        co.memoryBudget = budget;
        co.gpuMemoryBudget = gpuBudget;
        co.ioThreads = args->ioThreads;
        co.computeThreads = 1;  // the bake uses every core itself (TBB) or the one OpenCL queue
        co.prefetch = !args->noPrefetch;
        cache::StepCache cache(source, co);
        cache::Playback pb;
        pb.order = {range.first, range.last, args->loop, args->pingPong};
        pb.direction = args->backward ? -1 : +1;
        pb.stepsPerSecond = args->fps;
        cache.setPlayback(pb);

        cache::DensityReference reference;
        const cache::BakeIndex index = disk.index(ds.source(), params);
        if (const auto all = index.allStepsMax()) reference.setAllSteps(*all);
        reference.setPlaying(true);

        const std::size_t n = range.size();
        const std::size_t frames = args->frames     ? *args->frames
                                   : args->loop     ? 2 * n
                                   : args->pingPong ? std::max<std::size_t>(2 * n - 1, 1)
                                                    : n;
        std::printf(
            "plume play: %s (%s, %zu steps; playing %zu..%zu %s%s, %zu frames at %g steps/s)\n",
            args->file.c_str(), ds.layout().c_str(), ds.stepCount(), range.first, range.last,
            args->backward ? "backward" : "forward",
            args->loop       ? ", looping"
            : args->pingPong ? ", ping-pong"
                             : "",
            frames, args->fps);
        std::printf("  kernel   r = %.6g, h = %.6g%s\n", plan.radius, plan.voxelSize,
                    args->gradient ? ", with gradient" : "");
        std::printf("  backend  %s%s\n", kernels::backendName(resolved),
                    why.empty() ? "" : (" (" + why + ")").c_str());
        std::printf("  cache    %s\n", disk.folder(ds.source(), params).string().c_str());
        std::printf("  memory   budget %s MiB; prefetch %s; %u I/O threads, 1 bake thread\n",
                    mib(double(budget)).c_str(), args->noPrefetch ? "off" : "on", args->ioThreads);
        if (gpuBudget)
            std::printf("  gpu      budget %s MiB (headless: nothing uploaded, 0 used)\n",
                        mib(double(gpuBudget)).c_str());
        else
            std::printf("  gpu      budget unused (headless)\n");
        for (const std::string& w : plan.warnings) std::printf("  warning: %s\n", w.c_str());
        std::fflush(stdout);

        auto drainWarnings = [&] {
            for (const std::string& w : cache.takeWarnings())
                std::fprintf(stderr, "warning: %s\n", w.c_str());
        };
        auto tooLarge = [&](const cache::StepView& v) {
            if (v.failure == cache::StepView::Failure::TooLarge)
                throw plume::Error(v.error +
                                   ": raise --memory (the budget must hold at least one step)");
        };
        constexpr auto kPatience = std::chrono::minutes(10);  // a step that takes longer is a hang

        if (args->preload) {
            const auto t0 = Clock::now();
            int dir = pb.direction;
            std::size_t s = args->backward ? range.last : range.first;
            for (std::size_t k = 0; k < n; ++k) {
                cache.request(s);
                const cache::StepView v = cache.waitFor(s, kPatience);
                tooLarge(v);
                if (v.state == cache::StepView::State::Failed)
                    std::fprintf(stderr, "plume play: step %zu: %s\n", s, v.error.c_str());
                const auto next = pb.order.next(s, dir);
                if (!next) break;
                s = *next;
            }
            cache.waitIdle(kPatience);
            drainWarnings();
            const auto st = cache.stats();
            std::printf("preloaded %zu steps (%s MiB resident) in %.2f s\n", st.residentSteps,
                        mib(double(st.residentBytes)).c_str(),
                        std::chrono::duration<double>(Clock::now() - t0).count());
            if (st.residentSteps < n)
                throw plume::Error("--preload: the budget holds only " +
                                   std::to_string(st.residentSteps) + " of the " +
                                   std::to_string(n) + " steps; raise --memory");
        }

        if (args->stats)
            std::printf("%6s %6s %-7s %10s %-6s %6s %18s %6s %6s %6s\n", "frame", "step", "state",
                        "latency ms", "from", "shown", "resident MiB", "steps", "depth", "queue");
        const cache::StepCacheStats before =
            cache.stats();  // the play phase's counts, not the preload's
        const auto period = std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(1.0 / args->fps));
        std::vector<double> latencies;
        std::vector<std::size_t> stepBytes(n, 0);  // of each step shown: what the whole range needs
        std::size_t stalls = 0, stallsAfterFirst = 0, errors = 0, shown = 0, lateWakeups = 0;
        int dir = pb.direction;
        std::size_t step = args->backward ? range.last : range.first;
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
            tooLarge(v);
            const double latency = ms(ready - asked);
            if (!stall && ready - due > period) ++lateWakeups;  // this thread woke late: not the cache
            const bool failed = v.state == cache::StepView::State::Failed;
            if (failed) {
                ++errors;
                std::fprintf(stderr, "plume play: step %zu: %s\n", step, v.error.c_str());
            } else {
                ++shown;
                latencies.push_back(latency);
                reference.noteStep(v.data->meta.maxDensity);
                stepBytes[step - range.first] = v.data->bytes();
                if (stall) ++stalls, stallsAfterFirst += k > 0;
            }
            drainWarnings();
            if (args->stats) {
                const auto st = cache.stats();
                char resident[48];
                std::snprintf(resident, sizeof resident, "%s/%s",
                              mib(double(st.residentBytes)).c_str(),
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
            // A stalled step is shown when it arrives; the next is due a period after that.
            due = (stall ? ready : due) + period;
            const auto next = pb.order.next(step, dir);
            if (!next) break;
            step = *next;
        }
        const double wall = std::chrono::duration<double>(Clock::now() - start).count();
        const double refInUse = reference.value();
        const auto refSource = reference.source();
        reference.setPlaying(false);
        const auto st = cache.stats();
        const std::size_t played = shown + errors;
        std::printf("played %zu steps in %.2f s (%.2f steps/s; target %g)\n", played, wall,
                    double(played) / std::max(wall, 1e-9), args->fps);
        std::printf("  stalls   %zu of %zu (%.1f %%); %zu after the first step\n", stalls, shown,
                    100.0 * double(stalls) / double(std::max<std::size_t>(shown, 1)),
                    stallsAfterFirst);
        std::printf(
            "  latency  p50 %.2f ms, p99 %.2f ms, max %.2f ms (ready time minus request time)\n",
            percentile(latencies, 0.5), percentile(latencies, 0.99), percentile(latencies, 1.0));
        if (lateWakeups)
            std::printf("  late     %zu steps asked for more than a period late (this process was not "
                        "scheduled in time: a loaded machine)\n",
                        lateWakeups);
        if (errors) std::printf("  errors   %zu steps could not be shown\n", errors);
        std::printf(
            "  cache    peak %s MiB of %s MiB; %llu hits, %llu misses, %llu evictions, %llu "
            "cancelled, "
            "%llu dropped\n",
            mib(double(st.peakResidentBytes)).c_str(), mib(double(st.budgetBytes)).c_str(),
            static_cast<unsigned long long>(st.hits - before.hits),
            static_cast<unsigned long long>(st.misses - before.misses),
            static_cast<unsigned long long>(st.evictions),
            static_cast<unsigned long long>(st.cancelled),
            static_cast<unsigned long long>(st.dropped));
        std::printf(
            "  work     %llu loaded from disk (%.1f ms each), %llu baked (read %.1f ms + bake %.1f "
            "ms); "
            "prefetch depth %zu; largest step %s MiB\n",
            static_cast<unsigned long long>(st.loads), st.loadSeconds * 1e3,
            static_cast<unsigned long long>(st.bakes), st.readSeconds * 1e3, st.bakeSeconds * 1e3,
            st.prefetchDepth, mib(double(st.largestStepBytes)).c_str());
        std::size_t total = 0, distinct = 0;
        for (std::size_t b : stepBytes) total += b, distinct += b > 0;
        std::printf(
            "  steps    %s MiB each on average; %s MiB for the %zu distinct steps shown (budget "
            "%.0f %% of it)\n",
            mib(double(total) / double(std::max<std::size_t>(distinct, 1))).c_str(),
            mib(double(total)).c_str(), distinct,
            total ? 100.0 * double(budget) / double(total) : 0.0);
        std::printf("  gpu      %s\n",
                    st.gpuBudgetBytes
                        ? ("budget " + mib(double(st.gpuBudgetBytes)) + " MiB, 0 used").c_str()
                        : "unused");
        std::printf("  memory   peak RSS %s MiB\n", mib(double(peakRss())).c_str());
        std::printf("  rho ref  %.6g (%s; frozen while playing), %.6g on pause\n", refInUse,
                    cache::sourceName(refSource), reference.value());
        exitCode = errors ? 1 : 0;
    });
}

}  // namespace plume::cli
