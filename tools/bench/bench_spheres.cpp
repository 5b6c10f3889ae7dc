// SPDX-License-Identifier: MIT
// Particles as spheres (issue 8), Plume's side of the ParaView comparison
// (tools/bench/bench_spheres.sh runs both): one file, the first steps of it, colour by an
// attribute, through the same path as `plume view` (StepBakerSource with no density, the
// StepCache under a budget, FrameRenderer). Prints first render (read + upload + draw + read
// back), re-render (camera moved), step change from the cache (upload + draw of a prefetched
// step), spheres per second, points, the cache's resident bytes and the process's peak RSS.
// Usage: plume_bench_spheres FILE [--colour speed] [--steps 4] [--size 800x600] [--repeats 5]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "BenchCommon.h"
#include "plume/Bytes.h"
#include "plume/cache/StepBakerSource.h"
#include "plume/cache/StepCache.h"
#include "plume/ingest/BakePlan.h"
#include "plume/ingest/Dataset.h"
#include "plume/render/FrameRenderer.h"
#include "plume/render/Headless.h"

using namespace plume;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

double load() {
    std::ifstream f("/proc/loadavg");
    double l = 0;
    f >> l;
    return l;
}

}  // namespace

int main(int argc, char** argv) {
    std::string file, colour = "speed", size = "800x600";
    std::size_t steps = 4, repeats = 5;
    CLI::App app("Spheres: first render, re-render, step change from the cache, memory");
    app.add_option("FILE", file, "Particle file")->required();
    app.add_option("--colour", colour, "Colour attribute");
    app.add_option("--steps", steps, "Steps to change through");
    app.add_option("--size", size, "Image size WxH");
    app.add_option("--repeats", repeats, "Re-renders to time");
    CLI11_PARSE(app, argc, argv);
    int w = 800, h = 600;
    if (std::sscanf(size.c_str(), "%dx%d", &w, &h) != 2) return 2;
    try {
        const auto t0 = Clock::now();
        render::HeadlessRenderer gpu;
        const double contextSeconds = since(t0);
        render::Scene scene;
        scene.mode = render::RenderMode::Spheres;
        scene.particles.colourAttribute = colour;
        const ingest::Dataset ds = ingest::Dataset::open(file);
        const ingest::BakePlan plan = ingest::planBake(ds);
        cache::StepBakerOptions bo{{.density = false, .particles = scene.particleRequest()},
                                   kernels::Backend::Tbb};
        cache::StepBakerSource source(ds, plan, bo, nullptr);
        cache::StepCacheOptions co;
        co.memoryBudget = std::size_t(512) << 20;
        co.ioThreads = 2;
        cache::StepCache cache(source, co);
        cache::Playback pb;
        pb.order = {0, std::min(steps, ds.stepCount()) - 1, false, false};
        pb.stepsPerSecond = 1000;
        cache.setPlayback(pb);
        std::printf("plume_bench_spheres: %s, %zu particles in step 0, %dx%d on %s (load %.2f)\n",
                    file.c_str(), ds.step(0).count, w, h, gpu.device().c_str(), load());

        // First render: the request, the read (HDF5 + attribute) into the cache, upload, draw, read
        // back.
        const auto f0 = Clock::now();
        cache.request(0);
        const cache::StepView v0 = cache.waitFor(0, std::chrono::seconds(120));
        if (v0.state != cache::StepView::State::Ready) throw plume::Error("step 0: " + v0.error);
        const double readSeconds = since(f0);
        gpu.frame().upload(*v0.data);
        render::Image img = gpu.frame().render(scene, w, h, 1.0);
        const double first = since(f0);
        render::writePng(img, "/tmp/plume-bench-spheres.png");

        // Re-render: the camera moves, nothing is uploaded (draw + glFinish + read back).
        std::vector<double> re, pts;
        for (std::size_t r = 0; r < repeats; ++r) {
            scene.camera.azimuthDeg += 7;
            const auto t = Clock::now();
            img = gpu.frame().render(scene, w, h, 1.0);
            re.push_back(since(t));
        }
        // The same spheres as instanced quads (4 vertices each, storage buffers): the path the
        // sprites replaced, in the same run.
        std::vector<double> quads;
        gpu.frame().particles().setForceQuads(true);
        for (std::size_t r = 0; r < repeats; ++r) {
            scene.camera.azimuthDeg += 7;
            const auto t = Clock::now();
            img = gpu.frame().render(scene, w, h, 1.0);
            quads.push_back(since(t));
        }
        gpu.frame().particles().setForceQuads(false);
        render::Scene points = scene;
        points.mode = render::RenderMode::Points;
        for (std::size_t r = 0; r < repeats; ++r) {
            const auto t = Clock::now();
            img = gpu.frame().render(points, w, h, 1.0);
            pts.push_back(since(t));
        }
        render::writePng(img, "/tmp/plume-bench-points.png");
        // Step changes from the cache: wait until the prefetched steps are resident (not timed),
        // then each change is request + upload + draw + read back.
        cache.waitIdle(std::chrono::seconds(120));
        std::vector<double> change;
        for (std::size_t s = 1; s < std::min(steps, ds.stepCount()); ++s) {
            const auto t = Clock::now();
            const cache::StepView v = cache.request(s);
            if (v.state != cache::StepView::State::Ready) {
                std::printf("  step %zu was not resident (prefetch incomplete): skipped\n", s);
                continue;
            }
            gpu.frame().upload(*v.data);
            img = gpu.frame().render(scene, w, h, 1.0);
            change.push_back(since(t));
            cache.waitIdle(std::chrono::seconds(120));
        }
        const cache::StepCacheStats st = cache.stats();
        const double n = double(ds.step(0).count);
        std::printf("  sphere radius %.6g (world units: half the mean spacing)\n",
                    gpu.frame().particles().radius(scene));
        std::printf(
            "  context %.3f s; first render %.3f s (read into the cache %.3f s, upload + draw %.3f "
            "s)\n",
            contextSeconds, first, readSeconds, first - readSeconds);
        std::printf(
            "  re-render spheres %.3f s median of %zu -> %.3g spheres/s; points %.3f s -> %.3g "
            "points/s\n",
            median(re), re.size(), n / median(re), median(pts), n / median(pts));
        std::printf("  the same spheres as instanced quads %.3f s -> %.3g spheres/s\n",
                    median(quads), n / median(quads));
        std::printf(
            "  step change from the cache %.3f s median of %zu (request + upload %.1f MiB + "
            "draw)\n",
            median(change), change.size(), plume::toMiB(double(gpu.frame().stats().gpuBytes)));
        std::printf(
            "  memory: cache resident %.1f MiB (%zu steps, budget %.0f MiB), peak RSS %.0f MiB\n",
            plume::toMiB(double(st.residentBytes)), st.residentSteps,
            plume::toMiB(double(st.budgetBytes)), bench::peakRssMiB());
        std::printf(
            "RESULT quads=%.4f first=%.4f rerender=%.4f points=%.4f change=%.4f rss_mib=%.0f "
            "resident_mib=%.1f n=%.0f\n",
            median(quads), first, median(re), median(pts), median(change), bench::peakRssMiB(),
            plume::toMiB(double(st.residentBytes)), n);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "plume_bench_spheres: %s\n", e.what());
        return 1;
    }
    return 0;
}
