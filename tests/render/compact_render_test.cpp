// SPDX-License-Identifier: MIT
// The compact playback form on the GPU path (issue 15 item 2): u16 bricks, uploaded as R16 and
// shaded from central differences, draw the float32 path's picture (float blocks with the baked
// gradient) within the measured error; and the float path itself stays finite when gradients
// pass half floats' range (they did at 1e7 particles: black specks), since the picture of a
// density scaled by any factor, normalised by its maximum, is the same picture.
#include <gtest/gtest.h>

#include <random>

#include "RenderTestSupport.h"
#include "plume/cache/BrickVolume.h"
#include "plume/kernels/Kde.h"
#include "plume/render/Headless.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
using namespace plume::render;

namespace {

cache::BakedStep blob(double scale) {
    std::mt19937 rng(9);
    std::normal_distribution<float> g(0.0f, 0.1f);
    std::vector<float> xyz;
    for (int i = 0; i < 1500; ++i) xyz.insert(xyz.end(), {g(rng), g(rng) * 0.6f, g(rng) * 0.8f});
    cache::BakedStep s;
    const double r = 0.1, h = r / 4;
    s.blocks = kernels::bakeBinned(xyz, {r, h, true});
    for (float& v : s.blocks.density) v *= float(scale);
    for (float& v : s.blocks.gradient) v *= float(scale);
    s.blocks.maxDensity *= scale;
    s.frame = {{0, 0, 0}, h};
    s.hasGradient = true;
    s.meta.maxDensity = s.blocks.maxDensity;
    return s;
}

// Share of pixels that differ from the background (white).
double coverage(const Image& img) {
    std::size_t n = 0;
    for (std::size_t p = 0; p < img.rgba.size(); p += 4)
        n += img.rgba[p] < 250 || img.rgba[p + 1] < 250 || img.rgba[p + 2] < 250;
    return double(n) / double(img.rgba.size() / 4);
}

Image draw(const cache::BakedStep& s, Shading shading) {
    Scene scene;
    scene.shading = shading;
    scene.camera.azimuthDeg = 30, scene.camera.elevationDeg = 20;
    test::sharedGpu().volume().upload(s);
    return test::sharedGpu().volume().render(scene, 192, 160, s.meta.maxDensity);
}

}  // namespace

TEST(CompactForm, U16BricksDrawTheFloatPathsPicture) {
    const cache::BakedStep floats = blob(1.0);
    cache::BakedStep compact;
    compact.frame = floats.frame;
    compact.meta = floats.meta;
    compact.bricks = cache::quantise(cache::buildBrickVolume(floats.blocks, floats.frame),
                                     cache::TexelFormat::U16, floats.meta.maxDensity);
    ASSERT_TRUE(compact.hasVolume());
    for (Shading sh : {Shading::None, Shading::Phong, Shading::Gooch}) {
        SCOPED_TRACE(shadingName(sh));
        const Image a = draw(floats, sh), b = draw(compact, sh);
        const ImageDifference d = compareImages(a, b, 6);
        EXPECT_GT(d.psnr, 45.0);
        EXPECT_LT(d.fractionOver, 0.002);
        EXPECT_GT(coverage(b), 0.05) << "a picture, not an empty frame";
    }
    // u8 is coarser but the same picture.
    compact.bricks = cache::quantise(cache::buildBrickVolume(floats.blocks, floats.frame),
                                     cache::TexelFormat::U8, floats.meta.maxDensity);
    EXPECT_GT(compareImages(draw(floats, Shading::Phong), draw(compact, Shading::Phong), 0).psnr,
              35.0);
}

TEST(CompactForm, GradientsPastHalfFloatRangeStayFinite) {
    // rho and grad rho times 1e6: |grad rho| far past 65504. Normalised by its maximum it is the
    // same picture, baked gradient and all.
    const cache::BakedStep unit = blob(1.0), huge = blob(1e6);
    double top = 0;
    for (float v : huge.blocks.gradient) top = std::max(top, double(std::abs(v)));
    ASSERT_GT(top, 1e6);
    for (Shading sh : {Shading::Phong, Shading::Gooch}) {
        const ImageDifference d = compareImages(draw(unit, sh), draw(huge, sh), 2);
        EXPECT_GT(d.psnr, 50.0) << shadingName(sh);
        EXPECT_LT(d.maxAbs, 8.0) << shadingName(sh);
    }
}
