// SPDX-License-Identifier: MIT
// Frame times of the volume raycaster on this machine's GL (llvmpipe here): per demo, image
// size, effect, with and without empty-space skipping (same picture: PSNR printed), and the ray
// step's price in accuracy (PSNR against a fine-step reference) and time; with --upload-mib, the
// host-to-GPU bandwidth of a plain buffer upload (glNamedBufferSubData, then glFinish).
// Sizes are N (N x N) or WxH: --sizes 512,1920x1080.
// Issue 20: --quality prints, per integration (point samples or pre-integrated segments, with or
// without jittered ray starts) and ray step, the frame time and the PSNR against point samples
// at 1/16 voxel (the converged picture), in the scene of --scene (a scene file: camera, emphasis,
// shading, silhouettes); --file PATH --file-step N renders a data file's step (baked with the
// same plan as `plume bake`) instead of a demo. The skip table prints the bricks classified
// transparent under the scene's emphasis (--emphasis overrides it); after the bar, the same
// frame with bricks skipped only whole (no 4^3 parts), its CPU time and PSNR against no
// skipping, and how many 4^3 parts of the other bricks the default skips.
#include <CLI/CLI.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "BenchCommon.h"
#include "Gl.h"
#include "plume/Bytes.h"
#include "plume/Error.h"
#include "plume/cache/StepBaker.h"
#include "plume/ingest/BakePlan.h"
#include "plume/ingest/Dataset.h"
#include "plume/kernels/KdeOpenCl.h"
#include "plume/render/Headless.h"
#include "plume/render/Products.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;

namespace {

struct Size {
    int w = 0, h = 0;
    std::string label() const {
        return w == h ? std::to_string(w) : std::to_string(w) + "x" + std::to_string(h);
    }
};

Size parseSize(const std::string& text) {
    Size s;
    if (std::sscanf(text.c_str(), "%dx%d", &s.w, &s.h) == 2 && s.w > 0 && s.h > 0) return s;
    if (std::sscanf(text.c_str(), "%d", &s.w) == 1 && s.w > 0 &&
        text.find('x') == std::string::npos)
        return {s.w, s.w};
    throw plume::Error("bad size '" + text + "' (N or WxH)");
}

// Host-to-GPU bandwidth: `mib` MiB into one buffer, best of `repeats` timed uploads after one
// warm-up, each ended by glFinish (the driver may copy asynchronously).
void uploadBandwidth(int mib, int repeats) {
    const std::size_t bytes = std::size_t(mib) << 20;
    std::vector<unsigned char> host(bytes);
    for (std::size_t i = 0; i < bytes; ++i)
        host[i] = static_cast<unsigned char>(i * 2654435761u >> 24);
    GLuint id = 0;
    glCreateBuffers(1, &id);
    const render::gl::Buffer buffer(id);
    glNamedBufferStorage(id, GLsizeiptr(bytes), nullptr, GL_DYNAMIC_STORAGE_BIT);
    double best = 1e30;
    for (int rep = 0; rep <= repeats; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        glNamedBufferSubData(id, 0, GLsizeiptr(bytes), host.data());
        glFinish();
        const double t =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (rep > 0) best = std::min(best, t);
    }
    render::gl::check("upload bandwidth");
    std::printf("upload: %d MiB buffer, best of %d: %.1f ms, %.2f GB/s\n", mib, repeats, 1e3 * best,
                double(bytes) / best / 1e9);
}

// Step `index` of a data file, baked as `plume bake` plans it (gradient included).
cache::BakedStep bakeFileStep(const std::string& file, std::size_t index,
                              const render::Scene& scene) {
    const ingest::Dataset ds = ingest::Dataset::open(file);
    const ingest::BakePlan plan = ingest::planBake(ds, {});
    render::Scene shaded = scene;
    if (shaded.shading == render::Shading::None)
        shaded.shading = render::Shading::Phong;  // bake the gradient
    cache::StepBaker baker(ds, plan, {render::productsFor(shaded, plan), kernels::Backend::Auto},
                           nullptr);
    return baker.get(index).step;
}

// Frame time (min of `repeats`) and the picture.
double timedRender(render::HeadlessRenderer& gpu, const render::Scene& sc, Size size, double ref,
                   int repeats, render::Image* out) {
    double best = 1e30;
    for (int rep = 0; rep < repeats; ++rep) {
        *out = gpu.volume().render(sc, size.w, size.h, ref);
        best = std::min(best, gpu.volume().stats().renderSeconds);
    }
    return best;
}

// One row of the skip table: the frame with skipping and ray bounds (the default), with skipping
// but no bounds, and without skipping, each the min of `repeats` taken in turn (so a change of
// load hits all three alike); PSNR against no skipping and against the unbounded march.
// The process's CPU seconds (llvmpipe's threads included): less hit by other work on a shared
// machine than the wall clock.
double cpuSeconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct SkipRow {
    double skip = 0, unbounded = 0, noSkip = 0, psnr = 0, psnrUnbounded = 0, marched = 0;
    double cpuSkip = 0, cpuNoSkip = 0;  // CPU seconds, min of the repeats
    std::size_t transparent = 0;
    // Skipping bricks only whole (VolumeRenderer::setPartSkipping(false): before the 4^3 parts).
    double bricksOnly = 0, cpuBricksOnly = 0, psnrBricksOnly = 0;
    std::size_t parts = 0;
};
SkipRow skipRow(render::HeadlessRenderer& gpu, const render::Scene& scene, Size size, double ref,
                int repeats, const std::string& pngStem) {
    render::Scene noSkip = scene;
    noSkip.emptySpaceSkipping = false;
    SkipRow r{1e30, 1e30, 1e30, 0, 0, 0, 1e30, 1e30, 0, 1e30, 1e30, 0, 0};
    render::Image a, u, b, w;
    render::VolumeRenderer& v = gpu.volume();
    for (int rep = 0; rep < repeats; ++rep) {
        double c0 = cpuSeconds();
        a = v.render(scene, size.w, size.h, ref);
        r.cpuSkip = std::min(r.cpuSkip, cpuSeconds() - c0);
        r.skip = std::min(r.skip, v.stats().renderSeconds);
        r.transparent = v.stats().transparentBricks;
        r.parts = v.stats().transparentParts;
        const render::RayBoundsCoverage c = v.rayBoundsCoverage();
        r.marched = c.pixels ? double(c.marched) / double(c.pixels) : 1.0;
        v.setRayBounds(false);
        u = v.render(scene, size.w, size.h, ref);
        r.unbounded = std::min(r.unbounded, v.stats().renderSeconds);
        v.setRayBounds(true);
        c0 = cpuSeconds();
        b = v.render(noSkip, size.w, size.h, ref);
        r.cpuNoSkip = std::min(r.cpuNoSkip, cpuSeconds() - c0);
        r.noSkip = std::min(r.noSkip, v.stats().renderSeconds);
        v.setPartSkipping(false);
        c0 = cpuSeconds();
        w = v.render(scene, size.w, size.h, ref);
        r.cpuBricksOnly = std::min(r.cpuBricksOnly, cpuSeconds() - c0);
        r.bricksOnly = std::min(r.bricksOnly, v.stats().renderSeconds);
        v.setPartSkipping(true);
    }
    r.psnr = render::compareImages(a, b, 0).psnr;
    r.psnrBricksOnly = render::compareImages(w, b, 0).psnr;
    r.psnrUnbounded = render::compareImages(a, u, 0).psnr;
    if (!pngStem.empty()) {
        render::writePng(a, pngStem + "skip.png");
        render::writePng(b, pngStem + "noskip.png");
    }
    return r;
}

// Issue 20's table: integration x ray step against point samples at 1/16 voxel.
void qualityTable(render::HeadlessRenderer& gpu, const render::Scene& scene, Size size, double ref,
                  int repeats, const std::string& pngPrefix) {
    render::Scene fine = scene;
    fine.preintegration = false, fine.jitter = false, fine.rayStep = 1.0 / 16.0;
    render::Image reference;
    const double tFine = timedRender(gpu, fine, size, ref, 1, &reference);
    if (!pngPrefix.empty()) render::writePng(reference, pngPrefix + "reference.png");
    std::printf("quality (%s, %s): reference point samples at 1/16 voxel, %.0f ms\n",
                render::shadingName(scene.shading), size.label().c_str(), 1e3 * tFine);
    std::printf("%-16s %8s %10s %10s %10s %12s\n", "integration", "step vox", "ms", "x default",
                "PSNR dB", "max |diff|");
    double tDefault = 0;
    for (int config = 0; config < 4; ++config)
        for (double st : {1.0, 0.5, 0.25}) {
            render::Scene sc = scene;
            sc.preintegration = config >= 2, sc.jitter = config % 2 == 1, sc.rayStep = st;
            render::Image img;
            const double t = timedRender(gpu, sc, size, ref, repeats, &img);
            if (config == 0 && st == 1.0) tDefault = t;
            const auto d = render::compareImages(img, reference, 0);
            const char* names[4] = {"point", "point+jitter", "preint", "preint+jitter"};
            std::printf("%-16s %8.3f %10.1f %10.2f %10.1f %12.0f\n", names[config], st, 1e3 * t,
                        t / tDefault, d.psnr, d.maxAbs);
            std::fflush(stdout);
            if (!pngPrefix.empty() && st == 1.0)
                render::writePng(img, pngPrefix + std::string(names[config]) + ".png");
        }
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Volume raycaster frame times and ray-step accuracy"};
    std::vector<std::string> names{"karman", "jet", "dambreak"};
    std::vector<std::string> sizeArgs{"512", "1024"};
    std::vector<std::string> effectNames{"none", "phong", "gooch", "silhouettes"};
    bool noRayStep = false, quality = false;
    std::string file, sceneFile, emphasis, pngPrefix;
    std::size_t fileStep = 0;
    double skipOpacity = -1;
    int uploadMib = 0;
    bool devicesOnly = false;
    std::size_t steps = 20;
    int repeats = 3;
    app.add_option("--demos", names, "Demos (their last of --steps frames)");
    app.add_option("--sizes", sizeArgs, "Image sizes: N (square) or WxH")->delimiter(',');
    app.add_option("--effects", effectNames, "Effects: none,phong,gooch,silhouettes")
        ->delimiter(',');
    app.add_flag("--no-ray-step", noRayStep, "Skip the ray-step table");
    app.add_flag("--quality", quality,
                 "Issue 20's table: integration x ray step vs point samples at 1/16 voxel");
    app.add_option("--scene", sceneFile,
                   "Scene file for the quality and skip tables (camera, emphasis, shading)");
    app.add_option("--file", file, "Render this data file's step instead of the demos");
    app.add_option("--file-step", fileStep, "The file's step")->capture_default_str();
    app.add_option("--emphasis", emphasis,
                   "rhoMin,rhoMax,alpha1,alpha2 for every effect (else the scene's)");
    app.add_option("--skip-opacity", skipOpacity,
                   "Scene::skipOpacity for every effect (else the scene's)");
    app.add_option("--png", pngPrefix,
                   "Write the quality table's 1-voxel pictures (or the skip table's, with and "
                   "without skipping) with this path prefix");
    app.add_flag("--devices", devicesOnly,
                 "Only print the GL renderer and the OpenCL device, then exit");
    app.add_option("--upload-mib", uploadMib, "Also time a buffer upload of this many MiB (0: no)");
    app.add_option("--steps", steps, "Demo steps generated")->capture_default_str();
    app.add_option("--repeats", repeats, "Timed repetitions (min)")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    try {
        std::vector<Size> sizes;
        for (const std::string& a : sizeArgs) sizes.push_back(parseSize(a));
        if (sizes.empty()) throw plume::Error("no --sizes");
        render::HeadlessRenderer gpu;
        std::printf("device: %s\n", gpu.device().c_str());
        if (devicesOnly) {
            const kernels::OpenClStatus cl = kernels::openClStatus();
            if (cl.available)
                std::printf("opencl: %s (%s), %s\n", cl.device.c_str(), cl.platform.c_str(),
                            cl.gpu ? "gpu" : "cpu");
            else
                std::printf("opencl: none (%s)\n", cl.reason.c_str());
            return 0;
        }
        if (uploadMib > 0) uploadBandwidth(uploadMib, repeats);
        const render::Scene sceneBase =
            sceneFile.empty() ? render::Scene{} : render::loadScene(sceneFile);
        if (!file.empty()) names = {file};
        for (const std::string& name : names) {
            const cache::BakedStep s = file.empty()
                                           ? bench::bakeDemoLastFrame(name, steps, 12.0, true)
                                           : bakeFileStep(file, fileStep, sceneBase);
            gpu.volume().upload(s);
            std::printf(
                "\n%s: %llu particles, %zu bricks, %.1f MiB on the GPU, upload %.3f s "
                "(4^3 parts' ranges %.1f ms)\n",
                name.c_str(), static_cast<unsigned long long>(s.meta.particles),
                gpu.volume().stats().bricks, plume::toMiB(double(gpu.volume().stats().gpuBytes)),
                gpu.volume().stats().uploadSeconds, 1e3 * gpu.volume().stats().partRangesSeconds);
            if (quality) {
                qualityTable(gpu, sceneBase, sizes[0], s.meta.maxDensity, repeats, pngPrefix);
                continue;
            }
            std::printf(
                "%-12s %9s %9s %9s %9s %8s %8s %8s %8s %11s %8s %9s %9s %7s | %9s %9s "
                "%7s %8s %7s\n",
                "effect", "size", "skip ms", "unbounded", "no-skip", "speed-up", "x bounds",
                "PSNR dB", "vs unbnd", "transparent", "marched", "cpu skip", "cpu no-sk", "cpu x",
                "brk-only", "cpu brk", "x parts", "PSNR brk", "parts");
            struct Effect {
                const char* name;
                render::Scene scene;
            };
            std::vector<Effect> all;
            render::Scene plain = sceneBase;
            plain.shading = render::Shading::None;
            all.push_back({"none", plain});
            render::Scene phong = sceneBase;
            phong.shading = render::Shading::Phong;
            all.push_back({"phong", phong});
            render::Scene gooch = sceneBase;
            gooch.shading = render::Shading::Gooch;
            all.push_back({"gooch", gooch});
            render::Scene sil = phong;
            sil.silhouettes = true;
            sil.emphasis = {0.3, 0.6, 0.6, 0.05};
            all.push_back({"silhouettes", sil});
            std::vector<Effect> effects;
            for (const std::string& n : effectNames) {
                const auto it = std::find_if(all.begin(), all.end(),
                                             [&](const Effect& e) { return n == e.name; });
                if (it == all.end()) throw plume::Error("unknown effect '" + n + "'");
                effects.push_back(*it);
            }
            for (Effect& e : effects) {
                if (!emphasis.empty()) {
                    double v[4];
                    if (std::sscanf(emphasis.c_str(), "%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2],
                                    &v[3]) != 4)
                        throw plume::Error("--emphasis wants rhoMin,rhoMax,alpha1,alpha2");
                    e.scene.emphasis = {v[0], v[1], v[2], v[3]};
                }
                if (skipOpacity >= 0) e.scene.skipOpacity = skipOpacity;
            }
            for (const Effect& e : effects)
                for (const Size& size : sizes) {
                    const SkipRow r = skipRow(
                        gpu, e.scene, size, s.meta.maxDensity, repeats,
                        pngPrefix.empty() ? "" : pngPrefix + e.name + "-" + size.label() + "-");
                    std::printf(
                        "%-12s %9s %9.1f %9.1f %9.1f %8.2f %8.2f %8.1f %8.1f %11zu "
                        "%7.1f%% %9.1f %9.1f %7.2f | %9.1f %9.1f %7.2f %8.1f %7zu\n",
                        e.name, size.label().c_str(), 1e3 * r.skip, 1e3 * r.unbounded,
                        1e3 * r.noSkip, r.noSkip / r.skip, r.unbounded / r.skip, r.psnr,
                        r.psnrUnbounded, r.transparent, 100.0 * r.marched, 1e3 * r.cpuSkip,
                        1e3 * r.cpuNoSkip, r.cpuNoSkip / r.cpuSkip, 1e3 * r.bricksOnly,
                        1e3 * r.cpuBricksOnly, r.cpuBricksOnly / r.cpuSkip, r.psnrBricksOnly,
                        r.parts);
                    std::fflush(stdout);
                }
            if (noRayStep) continue;
            // Ray step: PSNR against a 1/16-voxel step, and time, at the first size.
            render::Scene ref = phong;
            ref.rayStep = 1.0 / 16.0;
            render::Image fine;
            gpu.volume().render(ref, sizes[0].w, sizes[0].h, s.meta.maxDensity);
            fine = gpu.volume().render(ref, sizes[0].w, sizes[0].h, s.meta.maxDensity);
            const double tFine = gpu.volume().stats().renderSeconds;
            std::printf("ray step (phong, %s): reference 1/16 voxel %.0f ms\n",
                        sizes[0].label().c_str(), 1e3 * tFine);
            std::printf("%10s %10s %10s %12s\n", "step vox", "ms", "PSNR dB", "max |diff|");
            for (double st : {2.0, 1.0, 0.5, 0.25, 0.125}) {
                render::Scene sc = phong;
                sc.rayStep = st;
                double best = 1e30;
                render::Image img;
                for (int rep = 0; rep < repeats; ++rep) {
                    img = gpu.volume().render(sc, sizes[0].w, sizes[0].h, s.meta.maxDensity);
                    best = std::min(best, gpu.volume().stats().renderSeconds);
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
