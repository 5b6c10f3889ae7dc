// SPDX-License-Identifier: MIT
// plume bake: density (and on request gradient) grids for a range of steps into the disk cache.
// Under an MPI launcher (mpirun, srun) the steps are shared among the ranks (ClusterBake.cpp).
#include <unistd.h>

#include <tbb/global_control.h>
#include <chrono>
#include <cstdio>
#include <optional>

#include "BakeRun.h"
#include "MpiJob.h"
#include "StepRange.h"
#include "plume/Error.h"

namespace plume::cli {

namespace {

/// Without MPI built in, N processes of one job would each bake every step: refuse, saying how
/// to get the MPI build. A launcher of one process (a Slurm job array's task) is a plain bake.
void refuseLauncherWithoutMpi() {
    const Launcher l = launcherFromEnvironment();
    if (!l.launched) return;
    const std::string how =
        "this plume was built without MPI: install Open MPI (Debian: apt-get install openmpi-bin "
        "libopenmpi-dev; "
        "tools/setup.sh does) and configure with -DPLUME_MPI=ON (docs/CLUSTER.md)";
    if (l.size > 1)
        throw plume::UsageError(
            l.variable + "=" + std::to_string(l.size) + " says this is one of " +
            std::to_string(l.size) + " processes of an MPI job, but " + how +
            "; each process would bake every step. Without MPI, split the steps "
            "yourself: one plume bake --steps a:b per process");
    printWarnings({l.variable + " says an MPI launcher started this process; " + how +
                   ". Baking as one process"});
}

int bakeHere(const BakeArgs& args) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const std::size_t memory = args.memory.empty() ? 0 : byteSizeFlag("--memory", args.memory);
    const ingest::BakePlanOptions planOptions =
        args.bake.planOptions(memory);  // malformed flags first
    args.bake.checkGradient(args.gradient);
    std::optional<tbb::global_control> threads;
    if (args.threads > 0)
        threads.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(args.threads));
    const std::string file = args.bake.inputPath(args.file, args.demo);
    ingest::OpenOptions open = args.dataset.options();
    if (memory && args.dataset.maxRead.empty()) open.maxReadBytes = memory;
    cache::Workspace ws(args.bake.workspace(file, open, double(memory)));
    const ingest::Dataset& ds = ws.dataset();
    const StepRange range = parseStepRange(args.steps, ds.stepCount());
    ws.plan(planOptions);
    const cache::ProductRequest products = args.products();
    cache::StepBaker baker = ws.baker(products, args.force);
    cache::DiskCache& disk = ws.disk();

    std::printf("plume bake: %s (%s, %zu steps; baking %zu..%zu)\n", file.c_str(),
                ds.layout().c_str(), ds.stepCount(), range.first, range.last);
    for (const std::string& line : ws.header(products)) std::printf("%s\n", line.c_str());
    printWarnings(ws.warnings());
    std::fflush(stdout);

    BakeTally tally(range.size(), args.stats, !args.quiet && ::isatty(2), false);
    tally.printStatsHeader();
    for (std::size_t i = range.first; i <= range.last; ++i) tally.add(bakeStep(baker, i, false));
    tally.printSummary(std::chrono::duration<double>(Clock::now() - t0).count(), ws,
                       disk.writesFailed());
    // Baking is for the cache: steps baked in memory only (the warning said why) are a failure.
    if (disk.writesFailed())
        std::fprintf(
            stderr,
            "plume bake: the disk cache could not be written: the steps were baked in memory "
            "and not kept\n");
    return tally.failed || disk.writesFailed() ? 1 : 0;
}

}  // namespace

void addBakeCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<BakeArgs>();
    CLI::App* cmd = app.add_subcommand(
        "bake", "Bake density (eq. 1) and optionally gradient (eq. 2) grids into the disk cache");
    cmd->add_option("FILE", args->file, "Particle file (or folder / pattern of a series)");
    cmd->add_option("--demo", args->demo,
                    "Bake a built-in demo (karman, jet, dambreak) instead of a file");
    cmd->add_option("--steps", args->steps,
                    "Steps to bake: i, a:b (inclusive), a: or :b (default: all)");
    cmd->add_flag("--gradient", args->gradient, "Also bake the analytic gradient (eq. 2)");
    args->bake.add(*cmd);
    cmd->add_option(
        "--memory", args->memory,
        "Memory for one step (per rank under MPI): bounds its grid and, without --max-read, its "
        "read (default: --max-grid and --max-read; under MPI half the node's RAM / its ranks)");
    cmd->add_option("--threads", args->threads,
                    "TBB threads (per rank under MPI; default: every core, under MPI the node's "
                    "cores / its ranks)")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--force", args->force, "Rebake steps the cache already holds");
    cmd->add_flag("--stats", args->stats, "Print a line per step (times, voxels, bytes)");
    cmd->add_flag("--quiet", args->quiet, "No progress bar");
    args->dataset.add(*cmd);

    cmd->callback([args, &exitCode] {
        if (mpiBuilt() && launcherFromEnvironment().launched) {
            exitCode = bakeAcrossRanks(*args);
            return;
        }
        refuseLauncherWithoutMpi();
        exitCode = bakeHere(*args);
    });
}

}  // namespace plume::cli
