// SPDX-License-Identifier: MIT
// The preview's quality table (issue 16, docs/ACCURACY.md): one step of a file baked exactly
// (u16 bricks, the default form) and as previews of every stride x voxel factor asked for, each
// rendered at --size with one camera (the step's robust extent); per preview the frame's PSNR
// and max |diff| (0-255, RGB) against the exact frame, normalised by its own maximum (what a
// first picture shows before any exact step is known) and by the exact step's, and the time of
// its read + bake against the exact bake's read + bake (the peer, in the same run). Usage:
//   plume_bench_preview --file FILE [--step N] [--scene S.json] [--size 512]
//                       [--strides 4,8,16,32] [--voxels 1,2] [--png PREFIX]
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "BenchProcess.h"
#include "plume/Error.h"
#include "plume/cache/Preview.h"
#include "plume/cache/StepBaker.h"
#include "plume/ingest/BakePlan.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Extent.h"
#include "plume/render/Framing.h"
#include "plume/render/Headless.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The frame of a step the way plume render frames it: its robust extent, padded by r / 2.
render::Box frameOf(const ingest::Dataset& ds, std::size_t step, double radius) {
    const ingest::Bounds b = ingest::robustExtent(ds.readStep(step, {.ids = false})).box;
    return render::padded({{b.lo.x, b.lo.y, b.lo.z}, {b.hi.x, b.hi.y, b.hi.z}}, 0.5 * radius);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Preview frames against the exact frame: PSNR, max |diff|, time"};
    std::string file, sceneFile, pngPrefix;
    std::size_t step = 0;
    int size = 512;
    std::vector<std::size_t> strides = {4, 8, 16, 32};
    std::vector<int> voxels = {1, 2};
    app.add_option("--file", file, "Particle file")->required();
    app.add_option("--step", step, "Step to bake and compare")->capture_default_str();
    app.add_option("--size", size, "Image size (N x N)")->capture_default_str();
    app.add_option("--scene", sceneFile, "Scene file (plume render --save-scene)");
    app.add_option("--strides", strides, "Preview strides")->delimiter(',');
    app.add_option("--voxels", voxels, "Preview voxel factors")->delimiter(',');
    app.add_option("--png", pngPrefix, "Write the frames as PREFIX<exact|sN-vF>.png");
    CLI11_PARSE(app, argc, argv);
    try {
        const ingest::Dataset ds = ingest::Dataset::open(file);
        const ingest::BakePlan plan = ingest::planBake(ds, {});
        render::Scene scene = sceneFile.empty() ? render::Scene{} : render::loadScene(sceneFile);
        if (!scene.camera.frame) scene.camera.frame = frameOf(ds, step, plan.radius);
        std::printf("plume_bench_preview: %s step %zu (%s, %zu particles), %dx%d, load %s\n",
                    file.c_str(), step, ds.layout().c_str(), ds.step(step).count, size, size,
                    bench::loadAverage().c_str());

        cache::StepBakerOptions o;  // the peer: the exact bake as plume render makes it
        o.products.bricks = cache::TexelFormat::U16;
        cache::StepBaker exact(ds, plan, o, nullptr);
        const auto te = Clock::now();
        const cache::StepOutcome e = exact.get(step);
        const double exactSeconds = since(te);
        const double exactMax = e.step.meta.maxDensity > 0 ? e.step.meta.maxDensity : 1.0;
        std::printf(
            "  exact: read %.3f s + bake %.3f s = %.3f s, voxel %.4g, %zu active voxels, "
            "max %.4g, %.2f MiB; peak RSS %.0f MiB\n",
            e.readSeconds, e.bakeSeconds, exactSeconds, plan.voxelSize,
            std::size_t(e.step.activeVoxels()), exactMax, double(e.step.bytes()) / 1048576.0,
            bench::peakRssMiB());
        render::HeadlessRenderer gpu;
        gpu.volume().upload(e.step);
        const render::Image ref = gpu.volume().render(scene, size, size, exactMax);
        if (!pngPrefix.empty()) render::writePng(ref, pngPrefix + "exact.png");

        std::printf("%-8s %7s %9s %9s %9s %9s %9s %9s %9s %8s %9s\n", "preview", "voxel", "sampled",
                    "read s", "bake s", "x exact", "max/ex", "PSNR dB", "max|d|", "PSNR ex",
                    "max|d| ex");
        for (const int f : voxels)
            for (const std::size_t s : strides) {
                const cache::PreviewParams params{s, f};
                const cache::PreviewBaker preview(ds, plan, params, nullptr);
                const auto tp = Clock::now();
                const cache::PreviewOutcome p = preview.get(step);
                const double seconds = since(tp);
                gpu.volume().upload(p.step);
                const double own = p.step.meta.maxDensity > 0 ? p.step.meta.maxDensity : 1.0;
                const render::Image a = gpu.volume().render(scene, size, size, own);
                const render::Image b = gpu.volume().render(scene, size, size, exactMax);
                const render::ImageDifference da = render::compareImages(a, ref, 0);
                const render::ImageDifference db = render::compareImages(b, ref, 0);
                if (!pngPrefix.empty())
                    render::writePng(a, pngPrefix + params.key(p.stride) + ".png");
                std::printf("%-8s %7d %9zu %9.3f %9.3f %9.3f %9.3f %9.1f %9.0f %8.1f %9.0f\n",
                            params.key(p.stride).c_str(), f, p.sampled, p.readSeconds,
                            p.bakeSeconds, seconds / exactSeconds, own / exactMax, da.psnr,
                            da.maxAbs, db.psnr, db.maxAbs);
                std::fflush(stdout);
            }
        std::printf(
            "  x exact: the preview's read + bake over the exact one's; max/ex: its "
            "maximum over the exact's; PSNR ex: normalised by the exact maximum; peak "
            "RSS %.0f MiB; %s\n",
            bench::peakRssMiB(), gpu.device().c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "plume_bench_preview: %s\n", e.what());
        return 1;
    }
    return 0;
}
