// SPDX-License-Identifier: MIT
// The compact playback form against the OpenVDB form (issue 15 item 2), on a data file's step:
// per form, the bytes of the step on disk and in memory, the load from the disk cache (warm page
// cache: what playback pays per step), the upload to this GL, and the rendered frame's error
// against the float32 path (the .vdb density with its baked gradient) at --size: PSNR and
// max |diff| over RGB. The peer of the load is OpenVDB's reader of the .vdb entries (the vdb
// rows), measured in the same run. Usage:
//   plume_bench_compact --file FILE [--step N] [--scene S.json] [--size 512] [--repeats 5]
//                       [--shading phong] [--emphasis a,b,c,d]
#include <CLI/CLI.hpp>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "BenchProcess.h"
#include "plume/Error.h"
#include "plume/cache/Allocator.h"
#include "plume/cache/DiskCache.h"
#include "plume/cache/StepBaker.h"
#include "plume/ingest/BakePlan.h"
#include "plume/ingest/Dataset.h"
#include "plume/render/Headless.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

struct Form {
    std::string name;
    std::optional<cache::TexelFormat> bricks;  // nothing: the vdb form
    bool gradient = false;                     // vdb form: with its baked gradient
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

std::uintmax_t entryBytes(const cache::DiskCache& disk, const ingest::SourceIdentity& src,
                          const cache::DensityParams& p, std::size_t step, const Form& f) {
    std::error_code ec;
    if (f.bricks) return fs::file_size(disk.bricksPath(src, p, step, *f.bricks), ec);
    std::uintmax_t b = fs::file_size(disk.entryPath(src, p, step, cache::Product::Density), ec);
    if (f.gradient) b += fs::file_size(disk.entryPath(src, p, step, cache::Product::Gradient), ec);
    return b;
}

cache::BakedStep loadForm(const cache::DiskCache& disk, const ingest::SourceIdentity& src,
                          const cache::DensityParams& p, std::size_t step, const Form& f) {
    std::vector<std::string> warnings;
    auto s = f.bricks ? disk.loadBricks(src, p, step, *f.bricks, &warnings)
                      : disk.load(src, p, step, f.gradient, &warnings);
    if (!s)
        throw plume::Error("the " + f.name + " entry did not load" +
                           (warnings.empty() ? "" : ": " + warnings[0]));
    return std::move(*s);
}

}  // namespace

int main(int argc, char** argv) {
    cache::tuneAllocatorForStreaming();  // as plume itself: the loads reuse freed memory
    CLI::App app{"Compact playback form vs the OpenVDB form: bytes, load, upload, frame error"};
    std::string file, shading, emphasis, sceneFile, pngPrefix;
    std::size_t step = 0;
    int size = 512, repeats = 5;
    app.add_option("--file", file, "Particle file")->required();
    app.add_option("--step", step, "Step to bake and measure")->capture_default_str();
    app.add_option("--size", size, "Image size (N x N)")->capture_default_str();
    app.add_option("--repeats", repeats, "Timed loads and uploads per form (median)")
        ->capture_default_str();
    app.add_option("--scene", sceneFile,
                   "Scene file (camera, colour map, emphasis: plume render --save-scene)");
    app.add_option("--shading", shading, "none, phong or gooch (default: the scene's, else phong)");
    app.add_option("--png", pngPrefix, "Write each form's frame as PREFIX<form>.png");
    app.add_option("--emphasis", emphasis,
                   "Range of emphasis rhoMin,rhoMax,alpha1,alpha2 (default: off)");
    CLI11_PARSE(app, argc, argv);
    try {
        const ingest::Dataset ds = ingest::Dataset::open(file);
        const ingest::BakePlan plan = ingest::planBake(ds, {});
        const cache::DensityParams params{plan.radius, plan.voxelSize, plan.frameOrigin};
        const fs::path root =
            fs::temp_directory_path() / ("plume-bench-compact-" + std::to_string(::getpid()));
        cache::DiskCache disk(root);
        const std::vector<Form> forms = {{"vdb + gradient", std::nullopt, true},
                                         {"vdb (central diff.)", std::nullopt, false},
                                         {"f32 bricks", cache::TexelFormat::F32, false},
                                         {"u16 bricks", cache::TexelFormat::U16, false},
                                         {"u8 bricks", cache::TexelFormat::U8, false}};
        std::printf("plume_bench_compact: %s step %zu (%s), load %s\n", file.c_str(), step,
                    ds.layout().c_str(), bench::loadAverage().c_str());
        // Bake every form into the cache, once each (vdb with the gradient, then each brick form).
        double bakeS[2] = {0, 0};
        std::uint64_t particles = 0;
        for (const Form& f : forms) {
            if (!f.bricks && !f.gradient) continue;  // written with the gradient
            cache::StepBakerOptions o;
            o.products.gradient = f.gradient;
            o.products.bricks = f.bricks;
            cache::StepBaker baker(ds, plan, o, &disk);
            const cache::StepOutcome out = baker.get(step);
            particles = out.step.meta.particles;
            if (f.gradient)
                bakeS[0] = out.bakeSeconds;
            else if (f.bricks == cache::TexelFormat::U16)
                bakeS[1] = out.bakeSeconds;
        }
        std::printf(
            "  particles %zu, radius %.4g, voxel %.4g; bake %.2f s with gradient (vdb), %.2f s u16 "
            "bricks "
            "(no gradient; bricks built in it)\n",
            std::size_t(particles), plan.radius, plan.voxelSize, bakeS[0], bakeS[1]);

        render::HeadlessRenderer gpu;
        render::Scene scene;
        if (!sceneFile.empty())
            scene = render::loadScene(sceneFile);
        else
            scene.shading = render::Shading::Phong;
        if (!shading.empty()) scene.shading = render::parseShading(shading);
        if (!emphasis.empty()) {
            render::EmphasisRange& e = scene.emphasis;
            if (std::sscanf(emphasis.c_str(), "%lf,%lf,%lf,%lf", &e.rhoMin, &e.rhoMax, &e.alpha1,
                            &e.alpha2) != 4)
                throw plume::Error("--emphasis: expected rhoMin,rhoMax,alpha1,alpha2");
        }
        std::printf(
            "  scene: %s, shading %s, emphasis %g,%g,%g,%g, %dx%d; rho normalised by the step's "
            "maximum\n",
            sceneFile.empty() ? "default camera" : sceneFile.c_str(),
            render::shadingName(scene.shading), scene.emphasis.rhoMin, scene.emphasis.rhoMax,
            scene.emphasis.alpha1, scene.emphasis.alpha2, size, size);
        render::Image reference;
        double vdbLoad = 0;
        std::printf("%-20s %10s %10s %10s %9s %10s %9s %10s\n", "form", "disk MiB", "mem MiB",
                    "load ms", "x vdb+g", "upload ms", "PSNR dB", "max|diff|");
        for (const Form& f : forms) {
            std::vector<double> loads, uploads;
            cache::BakedStep s;
            for (int r = 0; r < repeats; ++r) {
                const auto t0 = Clock::now();
                s = loadForm(disk, ds.source(), params, step, f);
                loads.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
                gpu.volume().upload(s);
                uploads.push_back(gpu.volume().stats().uploadSeconds);
            }
            const double ref = s.meta.maxDensity > 0 ? s.meta.maxDensity : 1.0;
            const render::Image img = gpu.volume().render(scene, size, size, ref);
            if (f.gradient) reference = img, vdbLoad = median(loads);
            if (!pngPrefix.empty()) {
                std::string tag =
                    f.name.substr(0, f.name.find(' ')) + (f.gradient ? "-gradient" : "");
                render::writePng(img, pngPrefix + tag + ".png");
            }
            const render::ImageDifference d = render::compareImages(img, reference, 0);
            std::printf("%-20s %10.2f %10.2f %10.1f %9.3f %10.1f %9.1f %10.0f\n", f.name.c_str(),
                        double(entryBytes(disk, ds.source(), params, step, f)) / 1048576.0,
                        double(s.bytes()) / 1048576.0, 1e3 * median(loads), median(loads) / vdbLoad,
                        1e3 * median(uploads), d.psnr, d.maxAbs);
            std::fflush(stdout);
        }
        std::printf(
            "  %s: peak RSS %.0f MiB; load = DiskCache read + verify + decode (median of %d, warm "
            "page "
            "cache); upload = VolumeRenderer::upload on %s\n",
            "memory", bench::peakRssMiB(), repeats, gpu.device().c_str());
        std::error_code ec;
        fs::remove_all(root, ec);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "plume_bench_compact: %s\n", e.what());
        return 1;
    }
    return 0;
}
