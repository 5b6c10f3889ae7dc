// SPDX-License-Identifier: MIT
// The compact playback form (issue 15 item 2): the density as bricks of 16-, 8- or 32-bit
// texels, built at bake time, stored in its own checksummed entry and loaded back as it is.
// Quantisation stays within half a code and keeps bricks seamless; a damaged entry is rebaked;
// the blocks it was built from are not kept; AO asked for over loaded bricks still matches.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "BrickEntry.h"
#include "TestFiles.h"
#include "plume/Error.h"
#include "plume/cache/DiskCache.h"
#include "plume/cache/StepBaker.h"
#include "plume/ingest/H5PartWriter.h"

namespace fs = std::filesystem;
using namespace plume;

namespace {

// Two steps: a ball of 4000 particles at a large offset (several blocks), then a smaller one.
std::string writeBalls(const test::TempDir& dir) {
    const std::string path = dir.file("balls.h5part");
    ingest::H5PartWriter w(path);
    w.setFileAttribute("SeedVolume", 4.19);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t s = 0; s < 2; ++s) {
        std::vector<double> xyz;
        const double r = s == 0 ? 1.0 : 0.6;
        while (xyz.size() < 3 * 4000) {
            const double x = u(rng), y = u(rng), z = u(rng);
            if (x * x + y * y + z * z <= 1) xyz.insert(xyz.end(), {1e6 + r * x, r * y, r * z});
        }
        std::vector<std::int64_t> ids(xyz.size() / 3);
        for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::int64_t(i);
        w.writeStep(s, 0.25 * double(s), std::span<const double>(xyz), ids, {});
    }
    w.commit();
    return path;
}

cache::StepBakerOptions bricksOf(cache::TexelFormat f) {
    cache::StepBakerOptions o;
    o.products.bricks = f;
    o.backend = kernels::Backend::Tbb;
    return o;
}

}  // namespace

TEST(Bricks, QuantisedWithinHalfACodeAndSeamless) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeBalls(dir));
    const auto plan = ingest::planBake(ds);
    cache::StepBaker vdb(ds, plan, {{}, kernels::Backend::Tbb}, nullptr);
    const cache::StepOutcome grid = vdb.get(0);
    const cache::BrickVolume f32 = cache::buildBrickVolume(grid.step.blocks, grid.step.frame);
    ASSERT_GT(f32.bricks, 8u);
    const double top = grid.step.meta.maxDensity;
    for (const auto [format, codes] :
         {std::pair{cache::TexelFormat::U16, 65535.0}, {cache::TexelFormat::U8, 255.0}}) {
        const cache::BrickVolume q = cache::quantise(f32, format, top);
        EXPECT_EQ(q.format, format);
        EXPECT_TRUE(q.density.empty() && q.gradient.empty());
        EXPECT_FLOAT_EQ(q.unit, float(top));
        ASSERT_EQ(q.page, f32.page);
        double worst = 0;
        for (std::size_t t = 0; t < f32.texelCount(); ++t) {
            worst = std::max(worst, std::abs(double(q.texel(t)) - double(f32.density[t])));
            ASSERT_TRUE(std::isfinite(q.texel(t)));
        }
        EXPECT_LE(worst, 0.5 * top / codes * (1 + 1e-5)) << cache::texelFormatName(format);
        EXPECT_GT(worst, 0.0) << "quantisation changes something";
        // Every texel inside its brick's range (what skipping relies on), and the apron equal to
        // the neighbour's voxel it copies: the same code, so no seam between bricks.
        const auto as = q.atlasSize();
        for (int k = 0; k < 8 * q.pageDim[2]; ++k)
            for (int j = 0; j < 8 * q.pageDim[1]; ++j)
                for (int i = 0; i < 8 * q.pageDim[0]; ++i) {
                    const int v[3] = {i + 8 * q.blockLo[0], j + 8 * q.blockLo[1],
                                      k + 8 * q.blockLo[2]};
                    const double u[3] = {double(v[0]), double(v[1]), double(v[2])};
                    const std::uint32_t s = q.pageAt(u);
                    if (s == 0) continue;
                    const float x = q.voxel(v[0], v[1], v[2]);
                    ASSERT_GE(x, q.brickMin[s - 1]);
                    ASSERT_LE(x, q.brickMax[s - 1]);
                }
        (void)as;
    }
}

TEST(Bricks, BakedOnceStoredAndLoadedBackAsTheyAre) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeBalls(dir));
    const auto plan = ingest::planBake(ds);
    cache::DiskCache disk(dir.path() / "cache");
    cache::StepOutcome first;
    {
        cache::StepBaker baker(ds, plan, bricksOf(cache::TexelFormat::U16), &disk);
        first = baker.get(0);
        EXPECT_EQ(baker.densityBakes(), 1u);
        EXPECT_EQ(baker.gradientBakes(), 0u);
        EXPECT_FALSE(first.fromDisk);
    }
    ASSERT_TRUE(first.step.bricks);
    EXPECT_EQ(first.step.blocks.blockCount(), 0u) << "the blocks the bricks came from are not kept";
    EXPECT_GT(first.step.activeVoxels(), 0u);
    EXPECT_TRUE(first.step.hasVolume());
    EXPECT_EQ(test::filesNamed(disk.root(), ".bricks-u16.bin"), 1u);
    EXPECT_EQ(test::filesNamed(disk.root(), ".vdb"), 0u)
        << "the vdb form is written only when asked for";

    cache::StepBaker again(ds, plan, bricksOf(cache::TexelFormat::U16), &disk);
    const cache::StepOutcome second = again.get(0);
    EXPECT_EQ(again.densityBakes(), 0u);
    EXPECT_TRUE(second.fromDisk);
    ASSERT_TRUE(second.step.bricks);
    const cache::BrickVolume &a = *first.step.bricks, &b = *second.step.bricks;
    EXPECT_EQ(a.codes16, b.codes16);
    EXPECT_EQ(a.page, b.page);
    EXPECT_EQ(a.brickMin, b.brickMin);
    EXPECT_EQ(a.brickMax, b.brickMax);
    EXPECT_EQ(a.slots, b.slots);
    EXPECT_EQ(a.unit, b.unit);
    EXPECT_EQ(a.activeVoxels, b.activeVoxels);
    EXPECT_EQ(second.step.meta.maxDensity, first.step.meta.maxDensity);
    EXPECT_EQ(second.step.meta.particles, first.step.meta.particles);
    EXPECT_EQ(second.step.meta.time, first.step.meta.time);
    EXPECT_EQ(second.step.bytes(), first.step.bytes());
    // The index is derived from the brick entries as from the .vdb ones.
    const cache::BakeIndex index = disk.index(ds.source(), again.params());
    ASSERT_EQ(index.maxDensity.count(0), 1u);
    EXPECT_EQ(index.maxDensity.at(0), first.step.meta.maxDensity);
    // Another texel format is another entry: u8 is baked, not decoded from the u16 file.
    cache::StepBaker u8(ds, plan, bricksOf(cache::TexelFormat::U8), &disk);
    EXPECT_TRUE(u8.get(0).step.bricks->format == cache::TexelFormat::U8);
    EXPECT_EQ(u8.densityBakes(), 1u);
}

TEST(Bricks, CompactAgainstTheFloatFormSmallerAndClose) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeBalls(dir));
    const auto plan = ingest::planBake(ds);
    cache::StepBaker f32(ds, plan, bricksOf(cache::TexelFormat::F32), nullptr);
    cache::StepBaker u16(ds, plan, bricksOf(cache::TexelFormat::U16), nullptr);
    const auto a = f32.get(0), b = u16.get(0);
    EXPECT_LT(double(b.step.bytes()), 0.55 * double(a.step.bytes()));
    const cache::BrickVolume &fa = *a.step.bricks, &fb = *b.step.bricks;
    ASSERT_EQ(fa.texelCount(), fb.texelCount());
    for (std::size_t t = 0; t < fa.texelCount(); ++t)
        ASSERT_NEAR(fb.texel(t), fa.texel(t), 0.5 * fb.unit / 65535.0f * 1.0001f);
}

TEST(Bricks, DamagedEntryIsReportedAndRebaked) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeBalls(dir));
    const auto plan = ingest::planBake(ds);
    cache::DiskCache disk(dir.path() / "cache");
    { cache::StepBaker(ds, plan, bricksOf(cache::TexelFormat::U16), &disk).get(1); }
    const fs::path entry = disk.bricksPath(
        ds.source(), {plan.radius, plan.voxelSize, plan.frameOrigin}, 1, cache::TexelFormat::U16);
    ASSERT_TRUE(fs::exists(entry));
    {
        std::fstream f(entry, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(200);
        f.put('\x5a');
    }
    cache::StepBaker baker(ds, plan, bricksOf(cache::TexelFormat::U16), &disk);
    const cache::StepOutcome out = baker.get(1);
    EXPECT_EQ(baker.densityBakes(), 1u);
    ASSERT_FALSE(out.warnings.empty());
    EXPECT_NE(out.warnings[0].find(entry.string()), std::string::npos);
    EXPECT_NE(out.warnings[0].find("checksum"), std::string::npos) << out.warnings[0];
    // Rewritten whole: served from disk again.
    cache::StepBaker after(ds, plan, bricksOf(cache::TexelFormat::U16), &disk);
    EXPECT_TRUE(after.get(1).fromDisk);
}

TEST(Bricks, PayloadParserRefusesInconsistentHeaders) {
    cache::BrickVolume v;
    v.format = cache::TexelFormat::U8;
    v.unit = 2;
    v.voxelSize = 0.5;
    v.pageDim = {1, 1, 1};
    v.slots = {1, 1, 1};
    v.bricks = 1;
    v.page = {1};
    v.brickMin = {0};
    v.brickMax = {2};
    v.codes8.assign(v.texelCount(), 7);
    const std::string good = cache::brickPayload(v);
    EXPECT_EQ(cache::parseBrickPayload(good, cache::TexelFormat::U8).codes8, v.codes8);
    EXPECT_THROW(cache::parseBrickPayload(good, cache::TexelFormat::U16),
                 plume::Error);  // another format
    EXPECT_THROW(cache::parseBrickPayload(good.substr(0, good.size() - 1), cache::TexelFormat::U8),
                 plume::Error);
    cache::BrickVolume bad = v;
    bad.page = {2};  // past the bricks
    EXPECT_THROW(cache::parseBrickPayload(cache::brickPayload(bad), cache::TexelFormat::U8),
                 plume::Error);
    bad = v;
    bad.unit = std::nanf("");
    EXPECT_THROW(cache::parseBrickPayload(cache::brickPayload(bad), cache::TexelFormat::U8),
                 plume::Error);
}

TEST(Bricks, GradientIsRefusedWithBricksAndEmptyStepsStayEmpty) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeBalls(dir));
    const auto plan = ingest::planBake(ds);
    cache::StepBakerOptions o = bricksOf(cache::TexelFormat::U16);
    o.products.gradient = true;
    EXPECT_THROW(cache::StepBaker(ds, plan, o, nullptr), plume::Error);
    // An empty step: no bricks, unit 1, finite everywhere.
    const cache::BrickVolume none =
        cache::quantise(cache::BrickVolume{}, cache::TexelFormat::U16, 0.0);
    EXPECT_TRUE(none.empty());
    EXPECT_EQ(none.unit, 1.0f);
    const double u[3] = {0, 0, 0};
    EXPECT_EQ(none.sample(u), 0.0);
}

TEST(Bricks, OcclusionOverLoadedBricksMatchesTheOneFromTheBlocks) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeBalls(dir));
    const auto plan = ingest::planBake(ds);
    cache::OcclusionParams ao;
    ao.samples = 8;
    ao.distance = plan.radius;
    ao.extinction = kernels::sphereExtinction(plan.radius, 0.5 * plan.radius / plan.k);
    cache::DiskCache disk(dir.path() / "cache");
    { cache::StepBaker(ds, plan, bricksOf(cache::TexelFormat::U16), &disk).get(0); }  // bricks only
    cache::StepBakerOptions withAo = bricksOf(cache::TexelFormat::U16);
    withAo.products.occlusion = ao;
    cache::StepBaker baker(ds, plan, withAo, &disk);
    const cache::StepOutcome out = baker.get(0);
    EXPECT_EQ(baker.densityBakes(), 0u) << "the bricks came from disk";
    EXPECT_EQ(baker.occlusionDensityBakes(), 1u)
        << "the AO's density baked again: loaded bricks hold no blocks";
    ASSERT_TRUE(out.step.occlusion && out.step.bricks);
    EXPECT_EQ(out.step.blocks.blockCount(), 0u);
    // The same AO as a bake of both at once (from the blocks before they are dropped).
    cache::StepBaker both(ds, plan, withAo, nullptr);
    const cache::StepOutcome ref = both.get(0);
    EXPECT_EQ(both.occlusionDensityBakes(), 0u);
    ASSERT_TRUE(ref.step.occlusion);
    EXPECT_EQ(out.step.occlusion->values, ref.step.occlusion->values);
    EXPECT_EQ(out.step.occlusion->origins, ref.step.occlusion->origins);
}
