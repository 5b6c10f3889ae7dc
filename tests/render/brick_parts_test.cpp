// SPDX-License-Identifier: MIT
// Issue 20: skipping the transparent 4^3 parts of bricks that are not transparent whole
// (render/src/BrickParts.h). The parts' ranges of a brick built by hand, the page entry's code,
// the ray bounds' cells; in a clump whose edge bricks are dense in one corner and faint in the
// others, the march really jumps parts (the CPU reference counts them, the GPU marks the same
// parts) and draws the same picture as without skipping.
#include <gtest/gtest.h>

#include <random>

#include "BrickParts.h"
#include "BrickVolume.h"
#include "RenderTestSupport.h"
#include "VolumeTransfer.h"
#include "plume/Error.h"
#include "plume/kernels/Kde.h"
#include "plume/render/Headless.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
using namespace plume::render;

namespace {

// One block at the origin whose density is `d` in its low corner (voxels 0..3 on every axis)
// and 0 elsewhere, beside an empty neighbour.
cache::BakedStep cornerBlock(float d) {
    cache::BakedStep s;
    s.blocks.origins = {{0, 0, 0}};
    s.blocks.density.assign(kernels::KdeBlocks::kVoxels, 0.0f);
    for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 4; ++i) s.blocks.density[std::size_t((k * 8 + j) * 8 + i)] = d;
    s.blocks.maxDensity = d;
    s.frame = {{0, 0, 0}, 0.1};
    s.meta.maxDensity = d;
    return s;
}

// A dense clump with a faint, wide halo: the bricks at the clump's edge hold dense and faint
// parts side by side.
cache::BakedStep clumpInHalo() {
    return test::clumpsStep(21, {0.0f}, 1500, 0.07f, 60, 0.3f, 0.08);
}

Scene clumpScene() {
    Scene sc;
    sc.shading = Shading::Phong;
    sc.emphasis = {0.2, 0.6, 0.6, 0.0};
    sc.camera.elevationDeg = 30;
    sc.camera.zoom = 2.5;
    return sc;
}

}  // namespace

TEST(BrickParts, RangesOfEachPartFromItsTexels) {
    const cache::BakedStep s = cornerBlock(2.0f);
    const BrickVolume v = buildBrickVolume(s);
    ASSERT_EQ(v.bricks, 1u);
    const BrickPartRanges r = brickPartRanges(v);
    ASSERT_EQ(r.slots(), 1u);
    // Part 0 (the low corner) reads texels 0..4: the dense voxels and the zero at voxel 4.
    EXPECT_EQ(r.lo[0], 0.0f);
    EXPECT_EQ(r.hi[0], 2.0f);
    for (int p = 1; p < 8; ++p) EXPECT_EQ(r.hi[std::size_t(p)], 0.0f) << "part " << p;
    // Exactly transparent: the seven empty parts, not the brick.
    const EmphasisRange e{0.2, 0.6, 0.6, 0.05};
    EXPECT_EQ(transparentParts(r, e, 1.0 / 2.0, 0.0), std::vector<std::uint8_t>{0xfe});
    EXPECT_EQ(transparentBricks(v, e, 1.0 / 2.0, 0.0), std::vector<std::uint8_t>{0});
    // Without a normalisation every density is 0: the whole brick.
    EXPECT_EQ(transparentParts(r, e, 0.0, 0.0), std::vector<std::uint8_t>{0xff});
    EXPECT_EQ(transparentBricks(v, e, 0.0, 0.0), std::vector<std::uint8_t>{1});
    // The quantised forms: the ranges of the decoded codes.
    const BrickVolume q = cache::quantise(v, cache::TexelFormat::U8, 2.0);
    const BrickPartRanges rq = brickPartRanges(q);
    EXPECT_FLOAT_EQ(rq.hi[0], 2.0f);
    EXPECT_EQ(rq.hi[7], 0.0f);
}

TEST(BrickParts, RangesMatchEveryTexelOfEachPartInEveryForm) {
    // Brute force over each part's 5^3 texels (BrickVolume::texel), float32 and both codes.
    const cache::BakedStep step = clumpInHalo();
    const BrickVolume f = buildBrickVolume(step);
    ASSERT_GT(f.bricks, 8u);
    const double top = step.meta.maxDensity;
    for (const BrickVolume& v : {f, cache::quantise(f, cache::TexelFormat::U16, top),
                                 cache::quantise(f, cache::TexelFormat::U8, top)}) {
        const BrickPartRanges r = brickPartRanges(v);
        ASSERT_EQ(r.slots(), v.bricks);
        const auto as = v.atlasSize();
        const std::size_t ax = std::size_t(as[0]), axy = ax * std::size_t(as[1]);
        for (std::size_t s = 0; s < v.bricks; ++s) {
            const std::size_t sx = std::size_t(v.slots[0]), sy = std::size_t(v.slots[1]);
            const std::size_t base =
                (s % sx) * 9 + (s / sx % sy) * 9 * ax + (s / (sx * sy)) * 9 * axy;
            for (int p = 0; p < 8; ++p) {
                float lo = 1e30f, hi = -1e30f;
                for (int k = 0; k <= 4; ++k)
                    for (int j = 0; j <= 4; ++j)
                        for (int i = 0; i <= 4; ++i) {
                            const float d = v.texel(base + std::size_t((p >> 2 & 1) * 4 + k) * axy +
                                                    std::size_t((p >> 1 & 1) * 4 + j) * ax +
                                                    std::size_t((p & 1) * 4 + i));
                            lo = std::min(lo, d), hi = std::max(hi, d);
                        }
                ASSERT_EQ(r.lo[8 * s + std::size_t(p)], lo) << "slot " << s << " part " << p;
                ASSERT_EQ(r.hi[8 * s + std::size_t(p)], hi) << "slot " << s << " part " << p;
            }
        }
    }
}

TEST(BrickParts, PageEntriesAndCells) {
    // Slot s + 1 at atlas place (s % 2, s / 2 % 3, s / 6) in a 2 x 3 x 2 atlas, plus one per axis.
    const std::vector<std::uint32_t> page = {0, 1, 12, 0};
    const std::vector<std::uint32_t> packed = packedPage(page, {2, 3, 2});
    EXPECT_EQ(packed[0], 0u);
    EXPECT_EQ(packed[1], 1u | 1u << 8 | 1u << 16);
    EXPECT_EQ(packed[2], 2u | 3u << 8 | 2u << 16);
    EXPECT_THROW(packedPage(page, {256, 1, 1}), plume::Error);
    std::vector<std::uint8_t> masks(12, 0);
    masks[0] = 0x01;  // slot 0: its part 0 transparent
    masks[11] = 0xff;
    std::size_t whole = 0, parts = 0;
    const std::vector<std::uint32_t> marked = withPartMasks(packed, page, masks, whole, parts);
    EXPECT_EQ(whole, 1u);
    EXPECT_EQ(parts, 1u);
    EXPECT_EQ(marked[1], packed[1] | 1u << 24);
    EXPECT_EQ(marked[2] >> 24, 0xffu);
    // The cells: 2 per block and axis; block 1 sampled but for its part 0, block 2 skipped.
    const SampledCells c = sampledCells(marked, {4, 1, 1}, true);
    EXPECT_EQ(c.dim, (std::array<int, 3>{8, 2, 2}));
    EXPECT_EQ(c.voxels, 4);
    std::size_t sampled = 0;
    for (std::uint32_t x : c.cells) sampled += x != 0;
    EXPECT_EQ(sampled, 7u);
    EXPECT_EQ(c.cells[2], 0u);  // block 1's part 0
    EXPECT_NE(c.cells[3], 0u);
    // Blocks only: block 1 sampled whole.
    const SampledCells b = sampledCells(marked, {4, 1, 1}, false);
    EXPECT_EQ(b.voxels, 8);
    EXPECT_EQ(b.cells, (std::vector<std::uint32_t>{0, 1, 0, 0}));
    // A side of 512 blocks would need 1024 part cells, past the bounds' 10-bit face code: the
    // blocks' cells instead.
    std::vector<std::uint32_t> wide(512, 0);
    wide[3] = marked[1];
    const SampledCells w = sampledCells(wide, {512, 1, 1}, true);
    EXPECT_EQ(w.voxels, 8);
    EXPECT_EQ(w.dim, (std::array<int, 3>{512, 1, 1}));
    EXPECT_EQ(w.cells[3], 1u);
}

TEST(BrickParts, TransparentPartsOfActiveBricksAreSkippedWithTheSamePicture) {
    const cache::BakedStep s = clumpInHalo();
    const double ref = s.meta.maxDensity;
    const Scene sc = clumpScene();
    Scene noSkip = sc;
    noSkip.emptySpaceSkipping = false;
    // The CPU reference: parts jumped inside bricks that are sampled, fewer samples, the same
    // picture.
    ReferenceStats with, without;
    const Image a = renderReference(s, sc, 80, 60, ref, nullptr, &with);
    const Image b = renderReference(s, noSkip, 80, 60, ref, nullptr, &without);
    EXPECT_GT(with.transparentParts, 0u);
    EXPECT_GT(with.partJumps, 0u);
    EXPECT_EQ(without.partJumps, 0u);
    EXPECT_LT(with.samples, without.samples);
    EXPECT_GT(compareImages(a, b, 0).psnr, 50.0);
    // The GPU marks the same parts and bricks, and draws the same picture with parts skipped,
    // with bricks skipped only whole, and without skipping.
    VolumeRenderer& v = test::sharedGpu().volume();
    v.upload(s);
    const Image ga = v.render(sc, 128, 96, ref);
    EXPECT_EQ(v.stats().transparentParts, with.transparentParts);
    EXPECT_EQ(v.stats().transparentBricks, with.transparentBricks);
    EXPECT_TRUE(v.stats().rayBounded);
    const std::size_t partFaces = v.stats().rayBoundFaces;
    v.setRayBounds(false);
    const Image gu = v.render(sc, 128, 96, ref);
    v.setRayBounds(true);
    EXPECT_EQ(compareImages(ga, gu, 0).maxAbs, 0.0);  // the bounds at the parts' faces: exact
    v.setPartSkipping(false);
    const Image gw = v.render(sc, 128, 96, ref);
    EXPECT_EQ(v.stats().transparentParts, 0u);
    EXPECT_NE(v.stats().rayBoundFaces, partFaces);
    v.setPartSkipping(true);
    const Image gb = v.render(noSkip, 128, 96, ref);
    EXPECT_GT(compareImages(ga, gb, 0).psnr, 50.0);
    EXPECT_GT(compareImages(ga, gw, 0).psnr, 50.0);
    // And the GPU's picture is the reference's.
    const Image ra = renderReference(s, sc, 128, 96, ref);
    EXPECT_GT(compareImages(ga, ra, 0).psnr, 40.0);
}

TEST(BrickParts, ExactlyEmptyPartsInTheMarchOfACornerBlock) {
    // Threshold 0: only the seven exactly empty parts of the corner block are skipped; the
    // reference jumps them and the picture is the one without skipping.
    const cache::BakedStep s = cornerBlock(1.0f);
    Scene sc;
    sc.skipOpacity = 0;
    sc.emphasis = {0.2, 0.6, 0.6, 0.05};
    sc.camera.elevationDeg = 25;
    sc.camera.azimuthDeg = 30;
    Scene noSkip = sc;
    noSkip.emptySpaceSkipping = false;
    ReferenceStats with, without;
    const Image a = renderReference(s, sc, 48, 36, 1.0, nullptr, &with);
    const Image b = renderReference(s, noSkip, 48, 36, 1.0, nullptr, &without);
    EXPECT_EQ(with.transparentParts, 7u);
    EXPECT_GT(with.partJumps, 0u);
    EXPECT_LT(with.samples, without.samples);
    EXPECT_GT(compareImages(a, b, 0).psnr, 50.0);
    test::sharedGpu().volume().upload(s);
    const Image ga = test::sharedGpu().volume().render(sc, 48, 36, 1.0);
    EXPECT_EQ(test::sharedGpu().volume().stats().transparentParts, 7u);
    EXPECT_GT(compareImages(ga, test::sharedGpu().volume().render(noSkip, 48, 36, 1.0), 0).psnr,
              50.0);
}
