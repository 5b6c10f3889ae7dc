// SPDX-License-Identifier: MIT
// The viewer's GPU residency (issue 15 item 3, `plume view --gpu-memory`) on steps of a disk
// cache in the compact form: the upload of one step on the --gpu-memory path
// (VolumeRenderer::show of a step not resident) against its peer, the one-step path plume render
// takes (VolumeRenderer::upload), measured in the same run on the same steps; the show of a
// resident step (a second pass over steps that fit: no upload); a loop over more steps than fit
// (every show evicts and uploads); and per phase the resident bytes against the budget and the
// process's resident set (on llvmpipe the textures are process memory). Usage:
//   plume_bench_gpumem --file FILE --cache DIR [--steps a:b] [--gpu-memory MiB] [--form u16]
//                      [--size 512] [--shading phong]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "BenchProcess.h"
#include "plume/Error.h"
#include "plume/ProcessMemory.h"
#include "plume/cache/Allocator.h"
#include "plume/cache/DiskCache.h"
#include "plume/ingest/BakePlan.h"
#include "plume/ingest/Dataset.h"
#include "plume/render/Headless.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}
double mean(const std::vector<double>& v) {
    double s = 0;
    for (const double x : v) s += x;
    return v.empty() ? 0 : s / double(v.size());
}

cache::TexelFormat parseForm(const std::string& f) {
    if (f == "u16") return cache::TexelFormat::U16;
    if (f == "u8") return cache::TexelFormat::U8;
    if (f == "f32") return cache::TexelFormat::F32;
    throw plume::Error("--form: expected u16, u8 or f32, not '" + f + "'");
}

struct Phase {
    std::vector<double> seconds;  // per show or upload
    render::GpuResidency before, after;
    double peakRssMiB = 0, rssMiB = 0;  // the phase's peak, and at its end
};

/// Each step once per pass through `take` (show or upload), then a frame drawn and read back as
/// the viewer draws one: outside the timing, and finished, so that the next upload's glFinish
/// does not wait for it (the viewer's buffer swap waits for its frame too).
template <class Take>
Phase run(render::HeadlessRenderer& gpu, const std::vector<cache::BakedStep>& steps,
          const render::Scene& scene, int size, int passes, Take take) {
    Phase p;
    p.before = gpu.volume().residency();
    bench::resetPeakRss();
    for (int pass = 0; pass < passes; ++pass)
        for (const cache::BakedStep& s : steps) {
            const auto t0 = std::chrono::steady_clock::now();
            take(s);
            p.seconds.push_back(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            (void)gpu.volume().render(scene, size, size, s.meta.maxDensity);
        }
    p.after = gpu.volume().residency();
    p.peakRssMiB = bench::peakRssMiB();
    p.rssMiB = toMiB(double(residentBytes()));
    return p;
}

void row(const char* name, const Phase& p, double peerMs) {
    const double ms = 1e3 * median(p.seconds);
    std::printf("%-32s %5zu %8.2f %8.2f %7.3f %8.1f %8.1f %6llu %7llu %8.0f %8.0f\n", name,
                p.seconds.size(), ms, 1e3 * mean(p.seconds), peerMs > 0 ? ms / peerMs : 0.0,
                toMiB(double(p.after.residentBytes)), toMiB(double(p.after.budgetBytes)),
                static_cast<unsigned long long>(p.after.uploads - p.before.uploads),
                static_cast<unsigned long long>(p.after.evictions - p.before.evictions),
                p.peakRssMiB, p.rssMiB);
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    // As plume itself (PLUME_MALLOC_DEFAULT=1: glibc's default): freed memory is kept for reuse.
    const bool tuned = cache::tuneAllocatorForStreaming();
    CLI::App app{
        "GPU residency of the viewer: upload on the --gpu-memory path vs the one-step "
        "path, resident shows, eviction, memory"};
    std::string file, cacheDir, steps = "0:19", form = "u16", shading = "phong";
    double gpuMiB = 0;
    int size = 512;
    app.add_option("--file", file, "Particle file the cache was baked from")->required();
    app.add_option("--cache", cacheDir, "Disk cache holding the steps (plume bake --cache)")
        ->required();
    app.add_option("--steps", steps, "Steps a:b to load (inclusive)")->capture_default_str();
    app.add_option("--gpu-memory", gpuMiB,
                   "Budget (MiB) of the fitting phase (default: all steps fit; the loop phase "
                   "gets half of what they need)");
    app.add_option("--form", form, "Compact form of the entries: u16, u8, f32")
        ->capture_default_str();
    app.add_option("--size", size, "Frame drawn after each show (N x N)")->capture_default_str();
    app.add_option("--shading", shading, "none, phong or gooch")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    try {
        std::size_t first = 0, last = 0;
        if (std::sscanf(steps.c_str(), "%zu:%zu", &first, &last) != 2 || last < first)
            throw plume::Error("--steps: expected a:b with a <= b, not '" + steps + "'");
        const ingest::Dataset ds = ingest::Dataset::open(file);
        const ingest::BakePlan plan = ingest::planBake(ds, {});
        const cache::DensityParams params{plan.radius, plan.voxelSize, plan.frameOrigin};
        const cache::DiskCache disk(cacheDir);
        const cache::TexelFormat format = parseForm(form);
        std::vector<cache::BakedStep> loaded;
        std::size_t hostBytes = 0;
        for (std::size_t i = first; i <= last; ++i) {
            std::vector<std::string> warnings;
            auto s = disk.loadBricks(ds.source(), params, i, format, &warnings);
            if (!s)
                throw plume::Error("step " + std::to_string(i) + " is not in " + cacheDir + " as " +
                                   form + " bricks" + (warnings.empty() ? "" : ": " + warnings[0]));
            hostBytes += s->bytes();
            loaded.push_back(std::move(*s));
        }
        render::HeadlessRenderer gpu;
        render::Scene scene;
        scene.shading = render::parseShading(shading);
        std::printf(
            "plume_bench_gpumem: %s steps %zu..%zu (%s bricks, %zu particles a step), "
            "load %s\n",
            file.c_str(), first, last, form.c_str(), std::size_t(loaded[0].meta.particles),
            bench::loadAverage().c_str());
        std::printf(
            "  %zu steps loaded: %.1f MiB in memory; shading %s, a %dx%d frame drawn "
            "after each; %s\n",
            loaded.size(), toMiB(double(hostBytes)), shading.c_str(), size, size,
            gpu.device().c_str());
        render::VolumeRenderer& v = gpu.volume();
        // One step alone gives its resident bytes: the budgets follow from them.
        v.setGpuBudget(0);
        v.show(loaded[0]);
        const std::size_t one = v.residency().residentBytes;
        const std::size_t fits = gpuMiB > 0 ? std::size_t(gpuMiB * 1048576.0)
                                            : one * loaded.size() + (std::size_t(1) << 20);
        std::printf("  one step resident: %.2f MiB (textures + page table and ranges)\n",
                    toMiB(double(one)));
        std::printf("%-32s %5s %8s %8s %7s %8s %8s %6s %7s %8s %8s\n", "phase", "shows", "med ms",
                    "mean ms", "x peer", "res MiB", "budg MiB", "upload", "evicted", "peak RSS",
                    "RSS end");
        const Phase peer = run(gpu, loaded, scene, size, 1, [&](const auto& s) { v.upload(s); });
        const double peerMs = 1e3 * median(peer.seconds);
        row("upload() one step (peer)", peer, peerMs);
        v.setGpuBudget(fits);
        const Phase miss = run(gpu, loaded, scene, size, 1, [&](const auto& s) { v.show(s); });
        row("show(), not resident: uploads", miss, peerMs);
        const Phase hit = run(gpu, loaded, scene, size, 1, [&](const auto& s) { v.show(s); });
        row("show(), 2nd pass, resident", hit, peerMs);
        v.setGpuBudget(std::max<std::size_t>(fits / 2, 1));
        const Phase loop = run(gpu, loaded, scene, size, 2, [&](const auto& s) { v.show(s); });
        row("show(), loop x2 over 2x budget", loop, peerMs);
        // A smaller budget evicts at once and hands the pages back: the resident set falls.
        const double rssBefore = toMiB(double(residentBytes()));
        v.setGpuBudget(one);
        std::printf("  setGpuBudget(one step): %zu resident, %.1f MiB; RSS %.0f -> %.0f MiB\n",
                    v.residency().residentSteps, toMiB(double(v.residency().residentBytes)),
                    rssBefore, toMiB(double(residentBytes())));
        std::printf(
            "  textures deleted %llu in all; ms = the show or upload alone (glFinish "
            "included), not the frame drawn after it; x peer = median over the peer's "
            "median; RSS in MiB, the peak reset at each phase; allocator %s\n",
            static_cast<unsigned long long>(loop.after.texturesDeleted),
            tuned ? "tuned as plume's" : "glibc's default");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "plume_bench_gpumem: %s\n", e.what());
        return 1;
    }
    return 0;
}
