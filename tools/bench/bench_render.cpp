// SPDX-License-Identifier: MIT
// Frame times of the volume raycaster on this machine's GL (llvmpipe here): per demo, image
// size, effect, with and without empty-space skipping (same picture: PSNR printed), and the ray
// step's price in accuracy (PSNR against a fine-step reference) and time.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "BenchCommon.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;

int main(int argc, char** argv) {
    CLI::App app{"Volume raycaster frame times and ray-step accuracy"};
    std::vector<std::string> names{"karman", "jet", "dambreak"};
    std::vector<int> sizes{512, 1024};
    std::size_t steps = 20;
    int repeats = 3;
    app.add_option("--demos", names, "Demos (their last of --steps frames)");
    app.add_option("--sizes", sizes, "Square image sizes");
    app.add_option("--steps", steps, "Demo steps generated")->capture_default_str();
    app.add_option("--repeats", repeats, "Timed repetitions (min)")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    try {
        render::HeadlessRenderer gpu;
        std::printf("device: %s\n", gpu.device().c_str());
        for (const std::string& name : names) {
            const cache::BakedStep s = bench::bakeDemoLastFrame(name, steps, 12.0, true);
            gpu.renderer().upload(s);
            std::printf("\n%s: %llu particles, %zu bricks, %.1f MiB on the GPU, upload %.3f s\n", name.c_str(),
                        static_cast<unsigned long long>(s.meta.particles), gpu.renderer().stats().bricks,
                        double(gpu.renderer().stats().gpuBytes) / 1048576.0, gpu.renderer().stats().uploadSeconds);
            std::printf("%-12s %6s %10s %10s %8s %8s\n", "effect", "size", "skip ms", "no-skip ms", "speed-up", "PSNR dB");
            struct Effect {
                const char* name;
                render::Scene scene;
            };
            std::vector<Effect> effects;
            render::Scene plain;
            plain.shading = render::Shading::None;
            effects.push_back({"none", plain});
            render::Scene phong;
            phong.shading = render::Shading::Phong;
            effects.push_back({"phong", phong});
            render::Scene gooch;
            gooch.shading = render::Shading::Gooch;
            effects.push_back({"gooch", gooch});
            render::Scene sil = phong;
            sil.silhouettes = true;
            sil.emphasis = {0.3, 0.6, 0.6, 0.05};
            effects.push_back({"silhouettes", sil});
            for (const Effect& e : effects)
                for (int size : sizes) {
                    auto timed = [&](render::Scene sc, render::Image* out) {
                        double best = 1e30;
                        for (int rep = 0; rep < repeats; ++rep) {
                            *out = gpu.renderer().render(sc, size, size, s.meta.maxDensity);
                            best = std::min(best, gpu.renderer().stats().renderSeconds);
                        }
                        return best;
                    };
                    render::Image a, b;
                    render::Scene noSkip = e.scene;
                    noSkip.emptySpaceSkipping = false;
                    const double ts = timed(e.scene, &a), tn = timed(noSkip, &b);
                    std::printf("%-12s %6d %10.1f %10.1f %8.2f %8.1f\n", e.name, size, 1e3 * ts, 1e3 * tn, tn / ts,
                                render::compareImages(a, b, 0).psnr);
                    std::fflush(stdout);
                }
            // Ray step: PSNR against a 1/16-voxel step, and time, at the first size.
            render::Scene ref = phong;
            ref.rayStep = 1.0 / 16.0;
            render::Image fine;
            gpu.renderer().render(ref, sizes[0], sizes[0], s.meta.maxDensity);
            fine = gpu.renderer().render(ref, sizes[0], sizes[0], s.meta.maxDensity);
            const double tFine = gpu.renderer().stats().renderSeconds;
            std::printf("ray step (phong, %d^2): reference 1/16 voxel %.0f ms\n", sizes[0], 1e3 * tFine);
            std::printf("%10s %10s %10s %12s\n", "step vox", "ms", "PSNR dB", "max |diff|");
            for (double st : {2.0, 1.0, 0.5, 0.25, 0.125}) {
                render::Scene sc = phong;
                sc.rayStep = st;
                double best = 1e30;
                render::Image img;
                for (int rep = 0; rep < repeats; ++rep) {
                    img = gpu.renderer().render(sc, sizes[0], sizes[0], s.meta.maxDensity);
                    best = std::min(best, gpu.renderer().stats().renderSeconds);
                }
                const auto d = render::compareImages(img, fine, 0);
                std::printf("%10.3f %10.1f %10.1f %12.0f\n", st, 1e3 * best, d.psnr, d.maxAbs);
            }
        }
        std::printf("\npeak RSS %.0f MiB\n", bench::peakRssMiB());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "plume_bench_render: %s\n", e.what());
        return 1;
    }
    return 0;
}
