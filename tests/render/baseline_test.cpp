// SPDX-License-Identifier: MIT
// Reference images: each effect on a small Karman demo step, compared with tests/baselines/.
// Metric: PSNR over RGB >= 35 dB and at most 1 % of pixels off by more than 8 levels (llvmpipe
// renders the baselines; another driver filters textures slightly differently). A missing
// baseline is written from this run and the test fails, so that someone looks at it first.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "plume/demo/Demo.h"
#include "plume/kernels/Kde.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
using namespace plume::render;

namespace {

// The baselines are llvmpipe's pictures: pin Mesa's software rasteriser (also on a machine with a
// GPU) before the first context is made. Values already set by the caller win.
const bool kPinnedToLlvmpipe = [] {
    ::setenv("EGL_PLATFORM", "surfaceless", 0);
    ::setenv("GALLIUM_DRIVER", "llvmpipe", 0);
    ::setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);
    return true;
}();

const cache::BakedStep& karmanStep() {
    static const cache::BakedStep step = [] {
        std::vector<float> xyz;
        demo::DemoOptions o;
        o.particles = 6000, o.steps = 12, o.seed = 1;
        const auto seed = demo::generate("karman", o, [&](const demo::Frame& f) { xyz.assign(f.xyz.begin(), f.xyz.end()); });
        const double r = kernels::kernelRadius(seed.volume, xyz.size() / 3, 12.0);
        cache::BakedStep s;
        s.blocks = kernels::bakeBinned(xyz, {r, r / 4, true});
        s.frame = {{0, 0, 0}, r / 4};
        s.hasGradient = true;
        s.meta.maxDensity = s.blocks.maxDensity;
        return s;
    }();
    return step;
}

void checkBaseline(const std::string& name, const Scene& scene) {
    static HeadlessRenderer gpu;
    gpu.renderer().upload(karmanStep());
    const Image img = gpu.renderer().render(scene, 200, 150, karmanStep().meta.maxDensity);
    const std::filesystem::path base = std::filesystem::path(PLUME_SOURCE_DIR) / "tests/baselines" / (name + ".png");
    const std::filesystem::path got = std::filesystem::temp_directory_path() / ("plume-" + name + ".png");
    writePng(img, got);
    if (!std::filesystem::exists(base)) {
        writePng(img, base);
        FAIL() << "no baseline " << base << ": wrote this run's picture there; look at it, then commit it";
    }
    const ImageDifference d = compareImages(img, readPng(base), 8);
    EXPECT_GE(d.psnr, 35.0) << name << ": this run's picture is " << got;
    EXPECT_LE(d.fractionOver, 0.01) << name << ": this run's picture is " << got;
}

Scene base() {
    Scene s;
    s.camera.elevationDeg = 55;
    s.background = {1, 1, 1};
    return s;
}

}  // namespace

TEST(Baselines, Plain) {
    Scene s = base();
    s.shading = Shading::None;
    checkBaseline("karman_plain", s);
}

TEST(Baselines, RangeOfEmphasis) {
    Scene s = base();
    s.shading = Shading::None;
    s.emphasis = {0.25, 0.5, 0.8, 0.02};
    s.colourMap = "inferno";
    checkBaseline("karman_emphasis", s);
}

TEST(Baselines, Phong) {
    Scene s = base();
    s.shading = Shading::Phong;
    checkBaseline("karman_phong", s);
}

TEST(Baselines, Gooch) {
    Scene s = base();
    s.shading = Shading::Gooch;
    checkBaseline("karman_gooch", s);
}

TEST(Baselines, Silhouettes) {
    Scene s = base();
    s.shading = Shading::Gooch;
    s.silhouettes = true;
    s.emphasis = {0.2, 0.6, 0.5, 0.05};
    checkBaseline("karman_silhouettes", s);
}
