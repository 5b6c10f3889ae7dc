// SPDX-License-Identifier: MIT
// Reference images: each effect on a small Karman demo step, compared with tests/baselines/
// (metric and missing-baseline rule in RenderTestSupport.h).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "RenderTestSupport.h"
#include "plume/demo/Demo.h"
#include "plume/kernels/Kde.h"
#include "plume/render/Headless.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
using namespace plume::render;

namespace {

const bool kPinnedToLlvmpipe = test::pinLlvmpipe();

const cache::BakedStep& karmanStep() {
    static const cache::BakedStep step = [] {
        std::vector<float> xyz;
        demo::DemoOptions o;
        o.particles = 6000, o.steps = 12, o.seed = 1;
        const auto seed = demo::generate(
            "karman", o, [&](const demo::Frame& f) { xyz.assign(f.xyz.begin(), f.xyz.end()); });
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
    gpu.volume().upload(karmanStep());
    test::expectBaseline(name, gpu.volume().render(scene, 200, 150, karmanStep().meta.maxDensity));
}

Scene base() {
    Scene s;
    s.camera.elevationDeg = 55;
    s.background = {1, 1, 1};
    return s;
}

}  // namespace

// Point samples without jitter: the picture before issue 20, against the baselines made then
// (and held tighter than the others: at most one level of rounding).
TEST(Baselines, Plain) {
    Scene s = base();
    s.shading = Shading::None;
    s.preintegration = false, s.jitter = false;
    checkBaseline("karman_plain", s);
    static HeadlessRenderer gpu;
    gpu.volume().upload(karmanStep());
    EXPECT_LE(compareImages(gpu.volume().render(s, 200, 150, karmanStep().meta.maxDensity),
                            readPng(test::sourceDir() / "tests/baselines/karman_plain.png"), 0)
                  .maxAbs,
              1.0);
}

TEST(Baselines, RangeOfEmphasis) {
    Scene s = base();
    s.shading = Shading::None;
    s.emphasis = {0.25, 0.5, 0.8, 0.02};
    s.colourMap = "inferno";
    s.preintegration = false, s.jitter = false;
    checkBaseline("karman_emphasis", s);
}

// The defaults since issue 20: pre-integrated segments.
TEST(Baselines, PlainPreintegrated) {
    Scene s = base();
    s.shading = Shading::None;
    checkBaseline("karman_plain_preint", s);
}

TEST(Baselines, RangeOfEmphasisPreintegratedJittered) {
    Scene s = base();
    s.shading = Shading::None;
    s.emphasis = {0.25, 0.5, 0.8, 0.02};
    s.colourMap = "inferno";
    s.jitter = true;
    checkBaseline("karman_emphasis_preint_jitter", s);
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
