// SPDX-License-Identifier: MIT
// Ambient occlusion in the volume raycaster (issue 8): the GPU path against the CPU reference with
// the AO term, AO switched off (or at strength 0) leaves the picture exactly as without a grid, AO
// darkens the inside more than the rim, and a reference image (tests/baselines/ball_ao.png).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include "RenderTestSupport.h"
#include "plume/kernels/Kde.h"
#include "plume/kernels/Occlusion.h"
#include "plume/render/Headless.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
using namespace plume::render;

namespace {

const bool kPinnedToLlvmpipe = [] {
    ::setenv("EGL_PLATFORM", "surfaceless", 0);
    ::setenv("GALLIUM_DRIVER", "llvmpipe", 0);
    ::setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);
    return true;
}();

// Two overlapping balls of particles (a crease between them) at frame origin `origin`, with
// their AO: spheres of radius r0 / 2, rays of length r.
cache::BakedStep balls(std::array<double, 3> origin = {0, 0, 0}) {
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    std::vector<float> xyz;
    const int n = 6000;
    while (xyz.size() < 3 * std::size_t(n)) {
        const float x = u(rng), y = u(rng), z = u(rng);
        if (x * x + y * y + z * z > 1.f) continue;
        const float shift = xyz.size() / 3 % 2 ? 0.55f : -0.55f;
        xyz.insert(xyz.end(), {0.6f * x + shift, 0.6f * y, 0.6f * z});
    }
    const double r = 0.15;  // finer than the k = 12 rule (0.5 here), so the crease shows
    cache::BakedStep s;
    s.blocks = kernels::bakeBinned(xyz, {r, r / 4, true});
    s.frame = {origin, r / 4};
    s.hasGradient = true;
    s.meta.maxDensity = s.blocks.maxDensity;
    s.occlusion =
        kernels::bakeOcclusion(s.blocks, s.frame, {16, r, kernels::sphereExtinction(r, 0.03), 2});
    return s;
}

HeadlessRenderer& gpu() {
    return test::sharedGpu();
}

Scene scene(bool ao, Shading shading = Shading::Phong) {
    Scene s;
    s.shading = shading;
    s.camera.elevationDeg = 35;
    s.background = {1, 1, 1};
    s.emphasis = {0.0, 1.0, 0.7, 0.05};
    s.ambientOcclusion.enabled = ao;
    s.ambientOcclusion.strength = 0.8;
    return s;
}

}  // namespace

TEST(OcclusionRender, GpuMatchesTheCpuReferenceWithAo) {
    const cache::BakedStep s = balls();
    ASSERT_TRUE(s.occlusion && !s.occlusion->empty());
    gpu().volume().upload(s);
    for (const Shading sh : {Shading::Phong, Shading::None, Shading::Gooch}) {
        const Scene sc = scene(true, sh);
        const Image g = gpu().volume().render(sc, 96, 64, s.meta.maxDensity);
        const Image r = renderReference(s, sc, 96, 64, s.meta.maxDensity);
        const ImageDifference d = compareImages(g, r, 3);
        EXPECT_LT(d.fractionOver, 0.01)
            << shadingName(sh) << ": max " << d.maxAbs << " psnr " << d.psnr;
        EXPECT_GT(d.psnr, 38.0) << shadingName(sh);
    }
}

TEST(OcclusionRender, OffOrStrengthZeroIsThePictureWithoutAo) {
    cache::BakedStep s = balls();
    gpu().volume().upload(s);
    const Image off = gpu().volume().render(scene(false), 96, 64, s.meta.maxDensity);
    Scene zero = scene(true);
    zero.ambientOcclusion.strength = 0;
    const Image none = gpu().volume().render(zero, 96, 64, s.meta.maxDensity);
    const Image on = gpu().volume().render(scene(true), 96, 64, s.meta.maxDensity);
    s.occlusion->values.assign(s.occlusion->values.size(), 0);  // a grid of zeros: no change either
    gpu().volume().upload(s);
    const Image zeros = gpu().volume().render(scene(true), 96, 64, s.meta.maxDensity);
    s.occlusion.reset();
    gpu().volume().upload(s);
    const Image without = gpu().volume().render(scene(false), 96, 64, s.meta.maxDensity);
    EXPECT_EQ(compareImages(off, without, 0).maxAbs, 0.0);
    EXPECT_EQ(compareImages(none, without, 0).maxAbs, 0.0);
    EXPECT_EQ(compareImages(zeros, without, 0).maxAbs, 0.0);
    // Switched on it darkens the object (the pixels it covers), never lightens.
    double sumOn = 0, sumWithout = 0;
    std::size_t covered = 0;
    for (std::size_t p = 0; p < without.rgba.size(); p += 4) {
        if (without.rgba[p] > 250 && without.rgba[p + 1] > 250 && without.rgba[p + 2] > 250)
            continue;
        ++covered;
        for (int c = 0; c < 3; ++c) {
            sumOn += on.rgba[p + std::size_t(c)], sumWithout += without.rgba[p + std::size_t(c)];
            EXPECT_LE(on.rgba[p + std::size_t(c)], without.rgba[p + std::size_t(c)] + 1);
        }
    }
    ASSERT_GT(covered, 100u);
    EXPECT_LT(sumOn / double(covered), sumWithout / double(covered) - 20.0);
    // AO enabled in the scene but the step has none (not baked): the plain picture, no failure.
    const Image missing = gpu().volume().render(scene(true), 96, 64, s.meta.maxDensity);
    EXPECT_EQ(compareImages(missing, without, 0).maxAbs, 0.0);
}

TEST(OcclusionRender, CreaseDarkerThanTheOuterRim) {
    const cache::BakedStep s = balls();
    // Where the balls meet (x = 0: the surface of the union is at y = 0.24) vs the far end of
    // one (x = -1.15), both just inside.
    const double crease = kernels::occlusionAt(*s.occlusion, {0.0, 0.2, 0.0});
    const double rim = kernels::occlusionAt(*s.occlusion, {-1.11, 0.0, 0.0});
    EXPECT_GT(crease, rim + 0.05) << "crease " << crease << " rim " << rim;
}

TEST(OcclusionRender, ReferenceImage) {
    const cache::BakedStep s = balls();
    gpu().volume().upload(s);
    const Image img = gpu().volume().render(scene(true), 200, 150, s.meta.maxDensity);
    const std::filesystem::path base = plume::test::sourceDir() / "tests/baselines/balls_ao.png";
    const std::filesystem::path got = std::filesystem::temp_directory_path() / "plume-balls_ao.png";
    writePng(img, got);
    writePng(gpu().volume().render(scene(false), 200, 150, s.meta.maxDensity),
             std::filesystem::temp_directory_path() / "plume-balls_no_ao.png");
    if (!std::filesystem::exists(base)) {
        writePng(img, base);
        FAIL() << "no baseline " << base
               << ": wrote this run's picture there; look at it, then commit it";
    }
    const ImageDifference d = compareImages(img, readPng(base), 8);
    EXPECT_GE(d.psnr, 35.0) << "this run's picture is " << got;
    EXPECT_LE(d.fractionOver, 0.01) << "this run's picture is " << got;
}
