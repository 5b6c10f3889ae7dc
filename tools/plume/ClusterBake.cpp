// SPDX-License-Identifier: MIT
// plume bake across the ranks of an MPI job (docs/CLUSTER.md). Every rank opens the dataset,
// plans the same bake and holds a StepBaker on the shared cache folder; rank 0 hands out the
// steps one at a time, largest first, to whichever rank is free (MpiJob::distribute), and alone
// prints the progress, the --stats lines, every rank's failures and the summary. Each entry is
// published atomically by the rank that baked it and the index is derived from the entries, so
// no rank writes anything shared and a killed job leaves a cache that a rerun completes.
#include <sched.h>
#include <unistd.h>

#include <tbb/global_control.h>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <optional>
#include <thread>

#include "BakeRun.h"
#include "ClusterTiles.h"
#include "MpiJob.h"
#include "StepRange.h"
#include "plume/Error.h"

namespace plume::cli {

Launcher launcherFromEnvironment() {
    auto number = [](const char* name) -> std::optional<int> {
        const char* v = std::getenv(name);
        if (!v || !*v) return std::nullopt;
        return std::max(0, std::atoi(v));
    };
    Launcher l;
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
        if (const auto n = number(name); n && !l.launched) l = {true, std::max(1, *n), 0, name};
    // srun --mpi=pmix: PMIx names the rank, Slurm the size.
    if (!l.launched && number("PMIX_RANK"))
        l = {true, std::max(1, number("SLURM_STEP_NUM_TASKS").value_or(1)), 0, "PMIX_RANK"};
    for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"})
        if (const auto r = number(name); l.launched && r) {
            l.rank = *r;
            break;
        }
    return l;
}

namespace {

/// What every rank sets up before the first step.
struct RankSetup {
    std::optional<tbb::global_control> threads;
    int threadCount = 1, cpusAllowed = 1;
    std::string file;
    std::unique_ptr<cache::Workspace> ws;
    std::optional<cache::StepBaker> baker;
    StepRange range;
};

int cpusAllowed() {
    cpu_set_t set;
    if (::sched_getaffinity(0, sizeof set, &set) != 0)
        return int(std::thread::hardware_concurrency());
    return CPU_COUNT(&set);
}

/// Runs `step` on every rank, then agrees: rank 0 prints each distinct error once (naming the
/// ranks when `everyRankRan` and not all of them had it), and every rank returns the worst exit
/// status.
int agreeOn(MpiJob& job, const std::function<void()>& step, bool everyRankRan = true) {
    ErrorMessage mine{0, ""};
    try {
        step();
    } catch (...) {
        mine = describeError(std::current_exception());
    }
    const std::vector<std::string> all = job.gather(mine.code ? mine.text : std::string());
    if (job.rank() == 0) {
        std::map<std::string, std::vector<int>> ranks;
        for (std::size_t r = 0; r < all.size(); ++r)
            if (!all[r].empty()) ranks[all[r]].push_back(int(r));
        for (const auto& [text, who] : ranks) {
            std::string prefix;
            if (everyRankRan && int(who.size()) != job.size()) {
                prefix = who.size() == 1 ? "rank " : "ranks ";
                for (std::size_t i = 0; i < who.size(); ++i)
                    prefix += (i ? "," : "") + std::to_string(who[i]);
                prefix += ": ";
            }
            std::fprintf(stderr, "%s%s", prefix.c_str(), text.c_str());
        }
    }
    return job.maxOver(mine.code);
}

void setUp(const BakeArgs& args, MpiJob& job, RankSetup& s) {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    s.threadCount = args.threads > 0 ? args.threads : std::max(1, int(cores) / job.nodeRanks());
    s.threads.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(s.threadCount));
    s.cpusAllowed = cpusAllowed();
    // --memory is per rank; by default the node's half of its RAM shared among its ranks.
    const std::size_t memory = args.memory.empty()
                                   ? ingest::halfThePhysicalMemory() / std::size_t(job.nodeRanks())
                                   : byteSizeFlag("--memory", args.memory);
    const ingest::BakePlanOptions planOptions = args.bake.planOptions(memory);
    args.bake.checkGradient(args.gradient);
    s.file = args.bake.inputPath(args.file, args.demo);
    ingest::OpenOptions open = args.dataset.options();
    if (args.dataset.maxRead.empty()) open.maxReadBytes = std::min(open.maxReadBytes, memory);
    s.ws = std::make_unique<cache::Workspace>(args.bake.workspace(s.file, open, double(memory)));
    s.range = parseStepRange(args.steps, s.ws->dataset().stepCount());
    s.ws->plan(planOptions);
    s.baker.emplace(s.ws->baker(args.products(), args.force));
}

/// Every rank must bake into the same folder: the same files (names, sizes, mtimes, sampled
/// bytes: the key holds no absolute path, so a node may mount the data elsewhere) and the same
/// plan. A node that sees an older copy would otherwise fill a second, partial cache without a
/// word.
void checkSameFolder(MpiJob& job, const RankSetup& s) {
    const cache::DiskCache& disk = s.ws->disk();
    const std::string mine = disk.folder(s.ws->dataset().source(), s.ws->params())
                                 .lexically_relative(disk.root())
                                 .string();
    const std::string root = job.broadcast(mine);
    if (mine != root)
        throw plume::Error("rank " + std::to_string(job.rank()) + " would bake into " + mine +
                           ", rank 0 into " + root + ": every rank must see the same files (" +
                           s.file + ": the same names, sizes and times) and the same flags");
}

/// The busy line(s) of the summary: every rank's time inside its steps, eight to a line.
void printBusy(const std::vector<double>& busy, double wall) {
    for (std::size_t r = 0; r < busy.size(); ++r) {
        if (r % 8 == 0) std::printf("%s  busy     ", r ? "\n" : "");
        std::printf("%srank %zu %.2f s", r % 8 ? ", " : "", r, busy[r]);
    }
    double sum = 0;
    for (double b : busy) sum += b;
    std::printf("\n           %.0f %% of %zu ranks x %.2f s wall\n",
                100.0 * sum / std::max(1e-9, wall * double(busy.size())), busy.size(), wall);
}

/// Test hook (tests/cli/mpi_bake_cli_test.cpp): PLUME_TEST_KILL_STEP=S makes the rank that is
/// handed step S die by SIGKILL before baking it, as a node lost mid-job: step S is certainly
/// left unbaked, whichever rank the queue gave it to.
void maybeDie(std::size_t step) {
    static const char* hook = std::getenv("PLUME_TEST_KILL_STEP");
    if (hook && *hook && std::strtoull(hook, nullptr, 10) == step) std::raise(SIGKILL);
}

}  // namespace

int bakeAcrossRanks(const BakeArgs& args) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const std::unique_ptr<MpiJob> job = MpiJob::start();
    const int rank = job->rank();
    RankSetup s;
    // With --demo, rank 0 first: it writes the demo file, which the others then find in place.
    // Otherwise every rank opens and plans at once.
    const bool rootFirst = !args.demo.empty();
    int code = 0;
    if (rootFirst)
        code = agreeOn(
            *job,
            [&] {
                if (rank == 0) setUp(args, *job, s);
            },
            false);
    if (code == 0)
        code = agreeOn(*job, [&] {
            if (!rootFirst || rank != 0) setUp(args, *job, s);
        });
    if (code == 0) code = agreeOn(*job, [&] { checkSameFolder(*job, s); });
    if (code != 0) return code;

    const ingest::Dataset& ds = s.ws->dataset();
    const int minCpus = -job->maxOver(-s.cpusAllowed);
    // Open MPI hands rank 0 a pty for stdout but a pipe for stderr: either says a terminal is
    // there.
    BakeTally tally(s.range.size(), args.stats,
                    rank == 0 && !args.quiet && (::isatty(1) || ::isatty(2)), true);
    if (rank == 0) {
        std::printf("plume bake: %s (%s, %zu steps; baking %zu..%zu)\n", s.file.c_str(),
                    ds.layout().c_str(), ds.stepCount(), s.range.first, s.range.last);
        for (const std::string& line : s.ws->header(args.products()))
            std::printf("%s\n", line.c_str());
        std::printf("  ranks    %d on %d node%s, %d TBB thread%s each%s\n", job->size(),
                    job->nodes(), job->nodes() == 1 ? "" : "s", s.threadCount,
                    s.threadCount == 1 ? "" : "s",
                    job->rootWorks() ? "" : "; rank 0 only serves the queue");
        std::vector<std::string> warnings = s.ws->warnings();
        if (minCpus < s.threadCount)
            warnings.push_back("a rank may run on only " + std::to_string(minCpus) + " core" +
                               (minCpus == 1 ? "" : "s") + " (the launcher's binding) for its " +
                               std::to_string(s.threadCount) +
                               " threads: mpirun --bind-to none, or --map-by ppr:R:node:pe=T, "
                               "gives each its cores");
        printWarnings(warnings);
        std::fflush(stdout);
        tally.printStatsHeader();
    }

    // Largest steps first (the counts are known without reading): the last steps handed out are
    // the short ones, so no rank is left with a long step while the others are done.
    std::vector<std::size_t> steps;
    for (std::size_t i = s.range.first; i <= s.range.last; ++i) steps.push_back(i);
    std::stable_sort(steps.begin(), steps.end(), [&](std::size_t a, std::size_t b) {
        return ds.step(a).count > ds.step(b).count;
    });
    const auto tq = Clock::now();
    std::vector<std::string> cuts;  // steps baked within --memory in slabs: spread below
    std::vector<double> busy = job->distribute(
        steps,
        [&](std::size_t i) {
            maybeDie(i);
            return bakeOrCut(*s.ws, *s.baker, i);
        },
        [&](int from, const std::string& text) {
            if (isCut(text)) {
                cuts.push_back(text);
                return;
            }
            tally.addJson(text, from);
        });
    const std::vector<double> tileBusy = spreadTiles(*job, *s.ws, *s.baker, cuts, tally);
    for (std::size_t r = 0; r < busy.size() && r < tileBusy.size(); ++r) busy[r] += tileBusy[r];
    const double wall = std::chrono::duration<double>(Clock::now() - tq).count();
    const bool writesFailed = job->maxOver(s.ws->disk().writesFailed() ? 1 : 0) != 0;
    int status = 0;
    if (rank == 0) {
        tally.printSummary(std::chrono::duration<double>(Clock::now() - t0).count(), *s.ws,
                           writesFailed);
        std::printf("  ranks    %d: %.2f steps/s over all ranks (%zu steps in %.2f s)\n",
                    job->size(), double(tally.done) / std::max(wall, 1e-9), tally.done, wall);
        printBusy(busy, wall);
        if (writesFailed)
            std::fprintf(
                stderr,
                "plume bake: the disk cache could not be written on some rank: those steps were "
                "baked in memory and not kept\n");
        status = tally.failed || writesFailed ? 1 : 0;
    }
    return job->maxOver(status);
}

}  // namespace plume::cli
