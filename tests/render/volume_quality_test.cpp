// SPDX-License-Identifier: MIT
// Issue 20: the pre-integration table against segments integrated independently in float64,
// jittered ray starts, transfer-function-aware empty-space skipping (same picture, bricks really
// skipped), and the motion settings.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "BrickVolume.h"
#include "RenderTestSupport.h"
#include "VolumeTransfer.h"
#include "plume/Error.h"
#include "plume/kernels/Kde.h"
#include "plume/render/ColourMap.h"
#include "plume/render/Headless.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
using namespace plume::render;

namespace {

// A dense core in a thin halo: sharp emphasis ranges cut it into shells (what bands).
cache::BakedStep shells() {
    std::mt19937 rng(5);
    std::normal_distribution<float> g(0.0f, 0.1f);
    std::vector<float> xyz;
    for (int i = 0; i < 900; ++i) xyz.insert(xyz.end(), {g(rng), g(rng) * 0.7f, g(rng) * 0.85f});
    for (int i = 0; i < 60; ++i)
        xyz.insert(xyz.end(), {0.5f + 0.3f * g(rng), 0.3f * g(rng), 0.3f * g(rng)});
    cache::BakedStep s;
    const double r = 0.12, h = r / 4;
    s.blocks = kernels::bakeBinned(xyz, {r, h, true});
    s.frame = {{0, 0, 0}, h};
    s.hasGradient = true;
    s.meta.maxDensity = s.blocks.maxDensity;
    return s;
}

double maxDiff(const std::array<double, 4>& a, const std::array<double, 4>& b) {
    double m = 0;
    for (int k = 0; k < 4; ++k) m = std::max(m, std::abs(a[std::size_t(k)] - b[std::size_t(k)]));
    return m;
}

}  // namespace

TEST(Preintegration, TableMatchesSegmentsIntegratedInFloat64) {
    const std::vector<EmphasisRange> ranges = {{0.3, 0.6, 0.6, 0.05},
                                               {0.31, 0.37, 0.16, 0.01},
                                               {0.0, 1.0, 0.5, 0.05},
                                               {0.55, 0.59, 1.0, 0.0}};
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> node(0, 255);
    for (const EmphasisRange& e : ranges)
        for (double step : {1.0, 0.25, 2.0}) {
            SCOPED_TRACE(std::to_string(e.rhoMin) + "-" + std::to_string(e.rhoMax) + " step " +
                         std::to_string(step));
            const ColourMap& cm = colourMap("inferno");
            const PreintegrationTable t = buildPreintegrationTable(cm, e, step);
            ASSERT_EQ(t.n, 256);
            double worst = 0;
            for (int trial = 0; trial < 60; ++trial) {
                const int i = node(rng), j = trial < 8 ? i : node(rng);  // constant segments too
                const double f = i / 255.0, b = j / 255.0;
                const auto exact = integrateSegment(cm, e, step, f, b, 20000);
                worst = std::max(worst, maxDiff(t.at(f, b), exact));
                // The opacity is 1 - exp(-step * mean extinction), whatever the order.
                EXPECT_NEAR(t.at(f, b)[3], t.at(b, f)[3], 1e-5);
            }
            EXPECT_LT(worst, 2e-3);
        }
    // A segment across the whole range of emphasis sees it although both ends lie outside: what
    // a point sample at either end misses.
    const EmphasisRange thin{0.45, 0.5, 1.0, 0.0};
    const PreintegrationTable t = buildPreintegrationTable(colourMap("viridis"), thin, 1.0);
    EXPECT_GT(t.at(0.2, 0.8)[3], 0.01);
    EXPECT_NEAR(t.at(0.2, 0.8)[3],
                integrateSegment(colourMap("viridis"), thin, 1.0, 0.2, 0.8, 20000)[3], 2e-3);
    EXPECT_THROW(buildPreintegrationTable(colourMap("viridis"), thin, 0.0), plume::Error);
}

TEST(Preintegration, GpuMatchesTheCpuReferenceWithJitter) {
    const cache::BakedStep s = shells();
    const double ref = s.meta.maxDensity;
    test::sharedGpu().volume().upload(s);
    for (Shading sh : {Shading::None, Shading::Phong, Shading::Gooch})
        for (bool jitter : {false, true}) {
            SCOPED_TRACE(std::string(shadingName(sh)) + (jitter ? " jitter" : ""));
            Scene sc;
            sc.shading = sh;
            sc.emphasis = {0.3, 0.6, 0.6, 0.05};
            sc.silhouettes = sh == Shading::Gooch;
            sc.jitter = jitter;
            sc.camera.distance = 1.4;
            sc.background = {0.1, 0.1, 0.15};
            const Image g = test::sharedGpu().volume().render(sc, 96, 64, ref);
            const ImageDifference d = compareImages(g, renderReference(s, sc, 96, 64, ref), 3);
            EXPECT_LT(d.fractionOver, 0.01) << "psnr " << d.psnr;
            EXPECT_GT(d.psnr, 38.0);
        }
}

TEST(Preintegration, JitterOffIsTheUnjitteredLatticeAndOnMovesIt) {
    const cache::BakedStep s = shells();
    Scene a;
    a.shading = Shading::None;
    a.preintegration = false;
    a.jitter = false;
    a.camera.distance = 1.4;
    test::sharedGpu().volume().upload(s);
    const Image off = test::sharedGpu().volume().render(a, 96, 64, s.meta.maxDensity);
    // The CPU reference with samples at the steps' centres, as before jitter existed.
    EXPECT_GT(compareImages(off, renderReference(s, a, 96, 64, s.meta.maxDensity), 0).psnr, 40.0);
    Scene b = a;
    b.jitter = true;
    const Image on = test::sharedGpu().volume().render(b, 96, 64, s.meta.maxDensity);
    EXPECT_GT(compareImages(on, off, 0).maxAbs, 0.0);
    // Fixed while the camera is still: the same frame twice is the same picture.
    EXPECT_EQ(compareImages(on, test::sharedGpu().volume().render(b, 96, 64, s.meta.maxDensity), 0)
                  .maxAbs,
              0.0);
}

// The point of it: at the default one-voxel step the picture (silhouettes: point samples draw
// rings of the step there) is closer to the converged one, and more so with refinement.
TEST(Preintegration, OneVoxelStepIsCloserToTheFineReference) {
    const cache::BakedStep s = shells();
    Scene sc;
    sc.shading = Shading::Gooch;
    sc.silhouettes = true;
    sc.emphasis = {0.3, 0.6, 0.6, 0.05};
    sc.camera.distance = 1.2;
    Scene fine = sc;
    fine.preintegration = false, fine.jitter = false, fine.rayStep = 1.0 / 16;
    Scene before = sc;
    before.preintegration = false, before.jitter = false;
    test::sharedGpu().volume().upload(s);
    const double ref = s.meta.maxDensity;
    const Image f = test::sharedGpu().volume().render(fine, 160, 120, ref);
    const double pBefore =
        compareImages(test::sharedGpu().volume().render(before, 160, 120, ref), f, 0).psnr;
    const double pAfter =
        compareImages(test::sharedGpu().volume().render(sc, 160, 120, ref), f, 0).psnr;
    Scene linear = sc;
    linear.silhouetteRefine = 1;
    const double pLinear =
        compareImages(test::sharedGpu().volume().render(linear, 160, 120, ref), f, 0).psnr;
    EXPECT_GT(pAfter, pBefore + 3.0) << "before " << pBefore << " dB, after " << pAfter << " dB";
    EXPECT_GT(pAfter, pLinear) << "refined " << pAfter << " dB, linear " << pLinear << " dB";
}

TEST(TransparentSkipping, BricksOfNoOpacityAreSkippedAndThePictureStays) {
    const cache::BakedStep s = shells();
    const BrickVolume v = buildBrickVolume(s);
    ASSERT_EQ(v.brickMax.size(), v.bricks);
    for (std::size_t b = 0; b < v.bricks; ++b) ASSERT_LE(v.brickMin[b], v.brickMax[b]);
    // Only the core: densities below 0.25 carry no opacity at all (alpha2 = 0, rhoMin 0.25...).
    Scene sc;
    sc.shading = Shading::Phong;
    sc.emphasis = {0.25, 0.6, 0.6, 0.0};
    sc.camera.distance = 1.4;
    const double ref = s.meta.maxDensity;
    // Eq. 3 is 0 only at rho = 0 (alpha2 = 0 makes it rho^2 alpha1 / rhoMin below the range), so
    // exactly transparent bricks are the all-zero ones; the threshold (skipOpacity) is what skips.
    auto count = [&](double invRef, double threshold) {
        std::size_t n = 0;
        for (std::uint8_t c : transparentBricks(v, sc.emphasis, invRef, threshold)) n += c;
        return n;
    };
    const std::size_t skipped = count(1.0 / ref, sc.skipOpacity);
    EXPECT_GT(skipped, 0u);
    EXPECT_LT(skipped, v.bricks);
    EXPECT_LE(count(1.0 / ref, 0.0), skipped);
    EXPECT_EQ(count(0.0, 0.0), v.bricks);  // no normalisation: every density is 0
    Scene noSkip = sc;
    noSkip.emptySpaceSkipping = false;
    ReferenceStats with, without;
    const Image a = renderReference(s, sc, 80, 60, ref, nullptr, &with);
    const Image b = renderReference(s, noSkip, 80, 60, ref, nullptr, &without);
    EXPECT_GT(with.transparentBricks, 0u);
    EXPECT_GT(with.transparentJumps, 0u);
    EXPECT_LT(with.samples, without.samples);
    EXPECT_EQ(without.transparentJumps, 0u);
    EXPECT_GT(compareImages(a, b, 0).psnr, 50.0);
    // The GPU: same picture, and the same bricks marked.
    test::sharedGpu().volume().upload(s);
    const Image ga = test::sharedGpu().volume().render(sc, 128, 96, ref);
    EXPECT_EQ(test::sharedGpu().volume().stats().transparentBricks, with.transparentBricks);
    const Image gb = test::sharedGpu().volume().render(noSkip, 128, 96, ref);
    EXPECT_EQ(test::sharedGpu().volume().stats().transparentBricks, 0u);
    EXPECT_GT(compareImages(ga, gb, 0).psnr, 50.0);
    // A change of emphasis re-classifies: a range with opacity everywhere skips fewer bricks.
    Scene wide = sc;
    wide.emphasis = {0.0, 1.0, 0.9, 0.9};
    test::sharedGpu().volume().render(wide, 32, 24, ref);
    EXPECT_LT(test::sharedGpu().volume().stats().transparentBricks, with.transparentBricks);
}

TEST(TransparentSkipping, OpacityBoundIsAnUpperBound) {
    const EmphasisRange e{0.3, 0.6, 0.6, 0.05};
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(0, 1);
    for (int k = 0; k < 200; ++k) {
        double lo = u(rng), hi = u(rng);
        if (lo > hi) std::swap(lo, hi);
        const double bound = blockOpacityBound(lo, hi, e);
        for (int q = 0; q <= 50; ++q) {
            const double rho = lo + (hi - lo) * q / 50.0;
            // Up to eq. 3's change over the 1/1024 spacing of the nodes the maximum is taken at.
            ASSERT_LE(1 - std::pow(1 - emphasisAlpha(rho, e), 8 * std::sqrt(3.0)), bound + 1e-4)
                << lo << " " << hi;
        }
    }
    EXPECT_EQ(blockOpacityBound(0, 0, e), 0.0);
}

TEST(Motion, CoarserStepWhileMovingAndSceneKeys) {
    Scene s;
    EXPECT_TRUE(s.preintegration);
    EXPECT_FALSE(s.jitter);
    EXPECT_EQ(s.silhouetteRefine, 4);
    EXPECT_EQ(whileMoving(s).rayStep, 2.0);
    s.rayStep = 3;
    EXPECT_EQ(whileMoving(s).rayStep, 3.0);  // never finer than the still frame
    s.motion.enabled = false;
    s.rayStep = 1;
    EXPECT_EQ(whileMoving(s).rayStep, 1.0);
    const Scene r = sceneFromJson(
        R"({"preintegration": false, "jitter": false, "skipOpacity": 0.01, "motion": {"enabled": true, "rayStep": 4, "scale": 0.25}})");
    EXPECT_FALSE(r.preintegration);
    EXPECT_FALSE(r.jitter);
    EXPECT_EQ(r.skipOpacity, 0.01);
    EXPECT_EQ(r.motion.rayStep, 4.0);
    EXPECT_EQ(r.motion.scale, 0.25);
    const Scene back = sceneFromJson(sceneToJson(r));
    EXPECT_EQ(back.motion.scale, 0.25);
    EXPECT_FALSE(back.jitter);
    for (const char* bad :
         {R"({"skipOpacity": 2})", R"({"silhouetteRefine": 0})", R"({"silhouetteRefine": 2.5})",
          R"({"motion": {"scale": 0}})", R"({"motion": {"speed": 1}})", R"({"jitter": 3})"}) {
        try {
            sceneFromJson(bad, "s.json");
            ADD_FAILURE() << bad;
        } catch (const plume::Error& e) {
            EXPECT_NE(std::string(e.what()).find("s.json"), std::string::npos) << e.what();
        }
    }
}
