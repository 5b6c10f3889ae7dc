// SPDX-License-Identifier: MIT
// Issue 20: ray bounds from proxy geometry (render/src/RayBounds.h). The faces between sampled
// and skipped blocks; in a volume built to have empty space (two clumps apart, a faint halo
// that the emphasis makes transparent) the bounded march leaves most of the box's pixels
// without a ray and draws the same picture as the march from the box's entry.
#include <gtest/gtest.h>

#include <random>

#include "RayBounds.h"
#include "RenderTestSupport.h"
#include "plume/Error.h"
#include "plume/kernels/Kde.h"
#include "plume/render/Headless.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
using namespace plume::render;

namespace {

constexpr std::uint32_t kPresent = 0x40000000u, kTransparent = 0x80000000u;

// Two dense clumps 1.6 apart along x with empty blocks between them, and a sparse halo around
// each (low density: transparent under an emphasis that starts above it).
cache::BakedStep twoClumps() {
    return test::clumpsStep(11, {-0.8f, 0.8f}, 800, 0.08f, 40, 0.25f, 0.1);
}

Scene clumpScene() {
    Scene sc;
    sc.shading = Shading::Phong;
    sc.emphasis = {0.2, 0.6, 0.6, 0.0};
    sc.camera.elevationDeg = 35;
    sc.camera.zoom = 2;
    return sc;
}

}  // namespace

TEST(RayBounds, FacesSeparateSampledFromSkippedBlocks) {
    // One sampled block in the middle of 3 x 3 x 3: its six faces.
    std::vector<std::uint32_t> page(27, 0);
    page[13] = kPresent;
    EXPECT_EQ(boundaryFaces(page, {3, 3, 3}).size(), 6u);
    // Two neighbours: the face between them is inside the sampled region.
    EXPECT_EQ(boundaryFaces({kPresent, kPresent}, {2, 1, 1}).size(), 10u);
    // At the table's edge the outside counts as skipped.
    EXPECT_EQ(boundaryFaces(std::vector<std::uint32_t>(8, kPresent), {2, 2, 2}).size(), 24u);
    // Transparent and empty blocks are skipped alike.
    EXPECT_EQ(boundaryFaces({kPresent | kTransparent, 0}, {2, 1, 1}).size(), 0u);
    EXPECT_EQ(boundaryFaces({kPresent, 0, kPresent}, {3, 1, 1}).size(), 12u);
    // The encoding: lattice point x | y << 10 | z << 20, the axis << 30.
    const std::vector<std::uint32_t> one = boundaryFaces({0, kPresent}, {2, 1, 1});
    ASSERT_EQ(one.size(), 6u);
    EXPECT_EQ(one[0], 1u);  // x = 1, normal to x: between block 0 (empty) and block 1
    EXPECT_THROW(boundaryFaces({kPresent}, {2, 1, 1}), plume::Error);
}

TEST(RayBounds, RaysStartAndEndAtSampledBricksWithTheSamePicture) {
    const cache::BakedStep s = twoClumps();
    const double ref = s.meta.maxDensity;
    VolumeRenderer& v = test::sharedGpu().volume();
    v.upload(s);
    const Scene sc = clumpScene();
    Scene noSkip = sc;
    noSkip.emptySpaceSkipping = false;
    // Without skipping the bounds are the box: the pixels the box covers.
    const Image boxed = v.render(noSkip, 160, 120, ref);
    ASSERT_TRUE(v.stats().rayBounded);
    const RayBoundsCoverage box = v.rayBoundsCoverage();
    v.setRayBounds(false);
    const Image plain = v.render(noSkip, 160, 120, ref);
    EXPECT_FALSE(v.stats().rayBounded);
    v.setRayBounds(true);
    EXPECT_EQ(compareImages(boxed, plain, 0).maxAbs, 0.0);
    // With skipping: the halo's bricks are transparent, the gap empty.
    const Image bounded = v.render(sc, 160, 120, ref);
    ASSERT_TRUE(v.stats().rayBounded);
    EXPECT_GT(v.stats().transparentBricks, 0u);
    EXPECT_GT(v.stats().rayBoundFaces, 0u);
    const RayBoundsCoverage c = v.rayBoundsCoverage();
    EXPECT_EQ(c.pixels, 160u * 120u);
    EXPECT_GT(c.marched, 0u);
    EXPECT_LT(c.marched, box.marched * 3 / 4) << c.marched << " of the box's " << box.marched;
    v.setRayBounds(false);
    const Image unbounded = v.render(sc, 160, 120, ref);
    v.setRayBounds(true);
    EXPECT_EQ(v.rayBoundsCoverage().marched, 0u);  // the last draw was not bounded
    const ImageDifference d = compareImages(bounded, unbounded, 0);
    EXPECT_EQ(d.maxAbs, 0.0) << "PSNR " << d.psnr << " dB";
    // Skipping draws (nearly) the picture without it.
    EXPECT_GT(compareImages(bounded, plain, 0).psnr, 50.0);
}

TEST(RayBounds, OffWhereTheNearPlaneCouldClipASampledBrick) {
    const cache::BakedStep s = twoClumps();
    VolumeRenderer& v = test::sharedGpu().volume();
    v.upload(s);
    Scene inside = clumpScene();
    inside.camera.target = {0.8, 0.0, 0.0};  // in the middle of a clump
    inside.camera.distance = 0.01;
    const Image a = v.render(inside, 64, 48, s.meta.maxDensity);
    EXPECT_FALSE(v.stats().rayBounded);
    v.setRayBounds(false);
    const Image b = v.render(inside, 64, 48, s.meta.maxDensity);
    v.setRayBounds(true);
    EXPECT_EQ(compareImages(a, b, 0).maxAbs, 0.0);
}

TEST(RayBounds, ATableTooWideForTheFaceCodeGetsNoBounds) {
    test::sharedGpu().makeCurrent();
    RayBounds bounds;
    std::vector<std::uint32_t> page(1023, 0);
    page[0] = page[1022] = kPresent;
    const double origin[3] = {0, 0, 0}, lo[3] = {0, 0, 0}, hi[3] = {1023 * 0.2, 0.2, 0.2};
    bounds.setFaces(page, {1023, 1, 1}, origin, 0.2);
    EXPECT_EQ(bounds.faces(), 0u);
    const ViewSetup view = viewFor(Scene{}, lo, hi, origin, 4.0 / 3.0);
    EXPECT_FALSE(bounds.draw(view, 35.0, 64, 48));
    // One block fewer: bounded.
    page.pop_back();
    bounds.setFaces(page, {1022, 1, 1}, origin, 0.2);
    EXPECT_EQ(bounds.faces(), 6u);
    const double firstHi[3] = {0.2, 0.2, 0.2};  // framing the first block
    EXPECT_TRUE(bounds.draw(viewFor(Scene{}, lo, firstHi, origin, 4.0 / 3.0), 35.0, 64, 48));
    EXPECT_GT(bounds.coverage().marched, 0u);
}
