// SPDX-License-Identifier: MIT
// The preview of a step (issue 16): every stride-th row (a file sorted in space still gives a
// preview of the whole cloud, not of a corner), at a coarser voxel, its density scaled so that
// it integrates to what the exact bake does; cached as an entry of its own and reused; asking
// for it changes neither the exact bake's keys nor its entries.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "TestFiles.h"
#include "plume/Error.h"
#include "plume/cache/DiskCache.h"
#include "plume/cache/Preview.h"
#include "plume/cache/StepBaker.h"
#include "plume/ingest/Error.h"
#include "plume/ingest/H5PartWriter.h"

namespace fs = std::filesystem;
using namespace plume;

namespace {

// One step of a slab [0, 10] x [0, 1] x [0, 1] with its rows sorted by x, as codes that write
// particles cell by cell do: its first rows all lie at the slab's left end.
std::string writeSortedSlab(const test::TempDir& dir, std::size_t n = 40000) {
    const std::string path = dir.file("slab.h5part");
    ingest::H5PartWriter w(path);
    w.setFileAttribute("SeedVolume", 10.0);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<std::array<double, 3>> p(n);
    for (auto& q : p) q = {10 * u(rng), u(rng), u(rng)};
    std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
    std::vector<double> xyz;
    for (const auto& q : p) xyz.insert(xyz.end(), q.begin(), q.end());
    std::vector<std::int64_t> ids(n);
    for (std::size_t i = 0; i < n; ++i) ids[i] = std::int64_t(1000 + i);
    w.writeStep(0, 0.5, std::span<const double>(xyz), ids, {});
    w.commit();
    return path;
}

// World x range of a brick volume's active blocks.
std::pair<double, double> xRange(const cache::BrickVolume& v) {
    int lo = INT32_MAX, hi = INT32_MIN;
    for (int z = 0; z < v.pageDim[2]; ++z)
        for (int y = 0; y < v.pageDim[1]; ++y)
            for (int x = 0; x < v.pageDim[0]; ++x)
                if (v.page[std::size_t((z * v.pageDim[1] + y) * v.pageDim[0] + x)])
                    lo = std::min(lo, x), hi = std::max(hi, x);
    const double block = 8 * v.voxelSize;
    return {v.origin[0] + (v.blockLo[0] + lo) * block,
            v.origin[0] + (v.blockLo[0] + hi + 1) * block};
}

// Integral of the density: the sum over every voxel of the active blocks times the voxel's volume.
double integral(const cache::BrickVolume& v) {
    double sum = 0;
    for (int z = 0; z < v.pageDim[2]; ++z)
        for (int y = 0; y < v.pageDim[1]; ++y)
            for (int x = 0; x < v.pageDim[0]; ++x) {
                if (!v.page[std::size_t((z * v.pageDim[1] + y) * v.pageDim[0] + x)]) continue;
                const int b[3] = {(v.blockLo[0] + x) * 8, (v.blockLo[1] + y) * 8,
                                  (v.blockLo[2] + z) * 8};
                for (int k = 0; k < 8; ++k)
                    for (int j = 0; j < 8; ++j)
                        for (int i = 0; i < 8; ++i) sum += v.voxel(b[0] + i, b[1] + j, b[2] + k);
            }
    return sum * v.voxelSize * v.voxelSize * v.voxelSize;
}

cache::StepBakerOptions exactBricks() {
    cache::StepBakerOptions o;
    o.products.bricks = cache::TexelFormat::U16;
    o.backend = kernels::Backend::Tbb;
    return o;
}

}  // namespace

TEST(Preview, AStridedReadIsEveryNthRowWithOrWithoutIds) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeSortedSlab(dir, 1000));
    const ingest::ParticleStep all = ds.readStep(0);
    // Positions alone: H5Part's strided selection; with ids: the whole read, subsampled.
    ingest::ReadRequest positions;
    positions.ids = false;
    positions.stride = 7;
    ingest::ReadRequest withIds;
    withIds.stride = 7;
    for (const ingest::ReadRequest& r : {positions, withIds}) {
        const ingest::ParticleStep s = ds.readStep(0, r);
        ASSERT_EQ(s.count(), 143u);  // ceil(1000 / 7)
        for (std::size_t k = 0; k < s.count(); ++k) {
            const glm::dvec3 d = s.position(k) - all.position(7 * k);
            ASSERT_LT(std::abs(d.x) + std::abs(d.y) + std::abs(d.z), 1e-5) << k;
        }
        EXPECT_GE(s.bounds.lo.x, all.bounds.lo.x - 1e-6);  // offsets from another origin
        EXPECT_GT(s.bounds.hi.x, 9.9);  // the sorted file's far end is in the sample
        ASSERT_EQ(s.ids.size(), s.count());
        if (r.ids) {
            EXPECT_TRUE(s.idsFromFile);
            EXPECT_EQ(s.ids[3], 1000 + 21);
        } else {
            EXPECT_EQ(s.ids[3], 21);  // row-index ids stay the file's row numbers
        }
    }
    ingest::ReadRequest zero;
    zero.stride = 0;
    EXPECT_THROW(ds.readStep(0, zero), ingest::IngestError);
}

TEST(Preview, ASortedFileGivesAPreviewOfTheWholeCloudWithTheSameIntegral) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeSortedSlab(dir));
    const auto plan = ingest::planBake(ds);
    cache::StepBaker exact(ds, plan, exactBricks(), nullptr);
    const cache::StepOutcome e = exact.get(0);
    ASSERT_TRUE(e.step.bricks);
    const cache::PreviewBaker preview(ds, plan, {16, 2}, nullptr);
    const cache::PreviewOutcome p = preview.get(0);
    ASSERT_TRUE(p.step.bricks && !p.step.bricks->empty());
    EXPECT_EQ(p.sampled, 2500u);
    EXPECT_EQ(p.declared, 40000u);
    EXPECT_DOUBLE_EQ(p.scale, 16.0);
    EXPECT_DOUBLE_EQ(p.step.bricks->voxelSize, 2 * plan.voxelSize);
    EXPECT_EQ(p.step.bricks->format, cache::TexelFormat::U16);

    // The whole slab, not its left end (the first 1/16 of the rows lie in x < 0.63).
    const auto [elo, ehi] = xRange(*e.step.bricks);
    const auto [plo, phi] = xRange(*p.step.bricks);
    const double block = 8 * p.step.bricks->voxelSize;
    EXPECT_LE(plo, elo + block);
    EXPECT_GE(phi, ehi - block);

    // N / n: the same density. Its integral matches the exact bake's within 3 % (a coarser voxel
    // sums the kernel less exactly; the sample itself is exact in the integral).
    const double ie = integral(*e.step.bricks), ip = integral(*p.step.bricks);
    EXPECT_NEAR(ip / ie, 1.0, 0.03) << ip << " vs " << ie;
    // ... and its maximum is of the same density, not 1/16 of it.
    EXPECT_NEAR(p.step.meta.maxDensity / e.step.meta.maxDensity, 1.0, 0.5);
}

TEST(Preview, IsCachedAsItsOwnEntryAndReused) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeSortedSlab(dir));
    const auto plan = ingest::planBake(ds);
    cache::DiskCache disk(dir.path() / "cache");
    const cache::PreviewBaker preview(ds, plan, {8, 2}, &disk);
    const cache::PreviewOutcome first = preview.get(0);
    EXPECT_FALSE(first.fromDisk);
    EXPECT_GT(first.bytesWritten, 0u);
    EXPECT_TRUE(fs::is_regular_file(preview.path(0)));
    EXPECT_EQ(preview.path(0).filename(), "step000000.preview-s8-v2.bin");
    const cache::PreviewOutcome again = preview.get(0);
    EXPECT_TRUE(again.fromDisk);
    EXPECT_EQ(preview.bakes(), 1u);
    EXPECT_EQ(again.step.bricks->codes16, first.step.bricks->codes16);
    EXPECT_EQ(again.step.meta.maxDensity, first.step.meta.maxDensity);
    EXPECT_EQ(again.sampled, first.sampled);
    // Another sample is another entry.
    const cache::PreviewBaker other(ds, plan, {4, 2}, &disk);
    EXPECT_FALSE(other.get(0).fromDisk);
    EXPECT_EQ(test::filesNamed(dir.path() / "cache", ".preview-"), 2u);

    // A damaged entry is said and rebaked, not shown.
    {
        std::fstream f(preview.path(0), std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(100);
        f.put('\x5a');
    }
    const cache::PreviewOutcome rebaked = preview.get(0);
    EXPECT_FALSE(rebaked.fromDisk);
    ASSERT_FALSE(rebaked.warnings.empty());
    EXPECT_NE(rebaked.warnings[0].find("unusable preview entry"), std::string::npos);
    EXPECT_EQ(preview.bakes(), 2u);
}

TEST(Preview, LeavesTheExactBakesKeysAndEntriesAsTheyAre) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeSortedSlab(dir));
    const auto plan = ingest::planBake(ds);
    const fs::path root = dir.path() / "cache";
    cache::DiskCache disk(root);
    const cache::DensityParams params{plan.radius, plan.voxelSize, plan.frameOrigin};
    const fs::path exactPath = disk.bricksPath(ds.source(), params, 0, cache::TexelFormat::U16);

    const cache::PreviewBaker preview(ds, plan, {16, 2}, &disk);
    preview.get(0);
    EXPECT_EQ(preview.path(0).parent_path(), exactPath.parent_path());  // beside, in its folder
    EXPECT_EQ(test::filesNamed(root, ".bricks-"), 0u);  // no exact entry made by the preview
    EXPECT_TRUE(disk.index(ds.source(), params).maxDensity.empty());  // nor counted as one
    EXPECT_FALSE(disk.loadBricks(ds.source(), params, 0, cache::TexelFormat::U16));

    // The exact bake afterwards: the same keys and file as without a preview, and its own
    // maximum in the index.
    cache::StepBaker exact(ds, plan, exactBricks(), &disk);
    EXPECT_EQ(exact.productKeys(), std::vector<std::string>{"kde"});
    const cache::StepOutcome e = exact.get(0);
    EXPECT_FALSE(e.fromDisk);
    EXPECT_TRUE(fs::is_regular_file(exactPath));
    EXPECT_EQ(disk.index(ds.source(), params).maxDensity.at(0), e.step.meta.maxDensity);
    test::TempDir other;
    cache::DiskCache alone(other.path() / "cache");
    cache::StepBaker without(ds, plan, exactBricks(), &alone);
    const cache::StepOutcome w = without.get(0);
    EXPECT_EQ(w.step.bricks->codes16, e.step.bricks->codes16);
    EXPECT_EQ(alone.bricksPath(ds.source(), params, 0, cache::TexelFormat::U16).filename(),
              exactPath.filename());
    EXPECT_TRUE(exact.get(0).fromDisk);
}

TEST(Preview, RefusesParametersOutOfRange) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeSortedSlab(dir, 100));
    const auto plan = ingest::planBake(ds);
    EXPECT_THROW(cache::PreviewBaker(ds, plan, {5000, 2}, nullptr), plume::Error);
    EXPECT_THROW(cache::PreviewBaker(ds, plan, {4, 0}, nullptr), plume::Error);
    // The automatic stride: a small step whole, a large one at most every 16th row.
    const cache::PreviewParams automatic;
    EXPECT_EQ(automatic.strideFor(100), 1u);
    EXPECT_EQ(automatic.strideFor(1000000), 4u);
    EXPECT_EQ(automatic.strideFor(100000000), 16u);
    EXPECT_EQ(automatic.key(16), "s16-v2");
    const cache::PreviewBaker baker(ds, plan, automatic, nullptr);
    EXPECT_EQ(baker.get(0).sampled, 100u);
}
