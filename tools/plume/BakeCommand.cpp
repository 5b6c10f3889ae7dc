// SPDX-License-Identifier: MIT
// plume bake: density (and on request gradient) grids for a range of steps into the disk cache.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "Commands.h"
#include "BakeFlags.h"
#include "StepRange.h"
#include "plume/Bytes.h"
#include "plume/Error.h"
#include "plume/cache/Workspace.h"

namespace plume::cli {

namespace {

std::string human(double v) {
    char buf[32];
    if (v >= 1e9) std::snprintf(buf, sizeof buf, "%.2f G", v / 1e9);
    else if (v >= 1e6) std::snprintf(buf, sizeof buf, "%.2f M", v / 1e6);
    else if (v >= 1e3) std::snprintf(buf, sizeof buf, "%.1f k", v / 1e3);
    else std::snprintf(buf, sizeof buf, "%.0f ", v);
    return buf;
}

void progressBar(std::size_t done, std::size_t total, double particlesPerSecond, double eta) {
    constexpr int kWidth = 30;
    const int filled = int(double(kWidth) * double(done) / double(std::max<std::size_t>(total, 1)));
    std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu steps  %sparticles/s  ETA %.0f s   ", filled,
                 "##############################", kWidth - filled, "", done, total,
                 human(particlesPerSecond).c_str(), eta);
    if (done == total) std::fprintf(stderr, "\n");
}

}  // namespace

void addBakeCommand(CLI::App& app, int& exitCode) {
    struct Args {
        std::string file, demo, steps;
        bool gradient = false, stats = false, force = false, quiet = false;
        DatasetFlags dataset;
        BakeFlags bake;
    };
    auto args = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand(
        "bake", "Bake density (eq. 1) and optionally gradient (eq. 2) grids into the disk cache");
    cmd->add_option("FILE", args->file, "Particle file (or folder / pattern of a series)");
    cmd->add_option("--demo", args->demo, "Bake a built-in demo (karman, jet, dambreak) instead of a file");
    cmd->add_option("--steps", args->steps, "Steps to bake: i, a:b (inclusive), a: or :b (default: all)");
    cmd->add_flag("--gradient", args->gradient, "Also bake the analytic gradient (eq. 2)");
    args->bake.add(*cmd);
    cmd->add_flag("--force", args->force, "Rebake steps the cache already holds");
    cmd->add_flag("--stats", args->stats, "Print a line per step (times, voxels, bytes)");
    cmd->add_flag("--quiet", args->quiet, "No progress bar");
    args->dataset.add(*cmd);

    cmd->callback([args, &exitCode] {
        using Clock = std::chrono::steady_clock;
        const auto t0 = Clock::now();
        const ingest::BakePlanOptions planOptions = args->bake.planOptions();  // malformed flags first
        args->bake.checkGradient(args->gradient);
        const std::string file = args->bake.inputPath(args->file, args->demo);
        cache::Workspace ws(args->bake.workspace(file, args->dataset.options()));
        const ingest::Dataset& ds = ws.dataset();
        const StepRange range = parseStepRange(args->steps, ds.stepCount());
        ws.plan(planOptions);
        cache::ProductRequest products;
        products.gradient = args->gradient;
        products.bricks = args->bake.bricks();
        cache::StepBaker baker = ws.baker(products, args->force);
        cache::DiskCache& disk = ws.disk();

        std::printf("plume bake: %s (%s, %zu steps; baking %zu..%zu)\n", file.c_str(),
                    ds.layout().c_str(), ds.stepCount(), range.first, range.last);
        for (const std::string& line : ws.header(products)) std::printf("%s\n", line.c_str());
        printWarnings(ws.warnings());
        std::fflush(stdout);

        const bool bar = !args->quiet && ::isatty(2);
        std::size_t done = 0, fromDisk = 0, failed = 0, particles = 0, voxels = 0, bytes = 0;
        double bakeSeconds = 0, workSeconds = 0, seenMax = 0;
        std::string device;
        if (args->stats)
            std::printf("%6s %10s %8s %8s %8s %8s %12s %12s %10s  %s\n", "step", "particles", "read s",
                        "bake s", "write s", "load s", "active vox", "max rho", "bytes", "from");
        for (std::size_t i = range.first; i <= range.last; ++i) {
            const auto ts = Clock::now();
            try {
                const cache::StepOutcome o = baker.get(i);
                for (const std::string& w : o.warnings) std::fprintf(stderr, "%swarning: %s\n", bar ? "\n" : "", w.c_str());
                if (o.fromDisk) ++fromDisk;
                else device = o.device;
                particles += o.particles;
                voxels += o.step.activeVoxels();
                bytes += o.bytesWritten;
                bakeSeconds += o.bakeSeconds;
                seenMax = std::max(seenMax, o.step.meta.maxDensity);
                if (args->stats)
                    std::printf("%6zu %10zu %8.3f %8.3f %8.3f %8.3f %12zu %12.6g %10zu  %s\n", i, o.particles,
                                o.readSeconds, o.bakeSeconds, o.writeSeconds, o.loadSeconds,
                                o.step.activeVoxels(), o.step.meta.maxDensity, o.bytesWritten,
                                o.fromDisk ? "cache" : kernels::backendName(o.backend));
            } catch (const plume::Error& e) {
                ++failed;
                std::fprintf(stderr, "%splume bake: step %zu: %s\n", bar ? "\n" : "", i, e.what());
            }
            ++done;
            workSeconds += std::chrono::duration<double>(Clock::now() - ts).count();
            if (bar) {
                const double perStep = workSeconds / double(done);
                progressBar(done, range.size(), double(particles) / std::max(workSeconds, 1e-9),
                            perStep * double(range.size() - done));
            }
        }
        const double total = std::chrono::duration<double>(Clock::now() - t0).count();
        const std::size_t baked = done - fromDisk - failed;
        std::printf("baked %zu steps, %zu from the cache, %zu failed, in %.2f s (%.3f s per step; bake "
                    "%.3f s per baked step, %sparticles/s)\n",
                    baked, fromDisk, failed, total, total / double(std::max<std::size_t>(done, 1)),
                    bakeSeconds / double(std::max<std::size_t>(baked, 1)),
                    human(baked ? double(particles) / std::max(bakeSeconds, 1e-9) : 0.0).c_str());
        if (!device.empty()) std::printf("  device   %s\n", device.c_str());
        std::printf("  voxels   %s active per step (mean); %s written\n",
                    human(double(voxels) / double(std::max<std::size_t>(done - failed, 1))).c_str(),
                    plume::formatBytes(double(bytes)).c_str());
        const cache::BakeIndex idx = ws.index();
        if (disk.writesFailed())
            std::printf("  max rho  %.6g over the %zu steps baked in memory (not kept)\n", seenMax, done - failed);
        else if (const auto all = idx.allStepsMax())
            std::printf("  max rho  %.6g over all %zu steps (the normalisation reference)\n", *all, idx.stepCount);
        else
            std::printf("  max rho  %.6g over the %zu of %zu steps baked so far\n", idx.seenMax(),
                        idx.maxDensity.size(), ds.stepCount());
        // Baking is for the cache: steps baked in memory only (the warning said why) are a failure.
        if (disk.writesFailed())
            std::fprintf(stderr, "plume bake: the disk cache could not be written: the steps were baked in memory "
                                 "and not kept\n");
        exitCode = failed || disk.writesFailed() ? 1 : 0;
    });
}

}  // namespace plume::cli
