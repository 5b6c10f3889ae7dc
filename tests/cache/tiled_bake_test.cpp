// SPDX-License-Identifier: MIT
// Bakes within a memory bound (issue 16 item 2, issue 15 item 3): a step streamed from its file
// and baked in slabs with a halo of r gives the untiled grid; a step streamed without tiling
// too; the bound decides when the baker streams; a slab that cannot fit is refused naming the
// flag; the streamed extent equals the one of the step held whole; a plan whose grid estimate
// exceeds the limit refuses at the first bake, not when every step is already in the cache; the
// first step's extent is kept in the disk cache, so a baked sequence plans without reading it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "TestFiles.h"
#include "plume/Error.h"
#include "plume/cache/DiskCache.h"
#include "plume/cache/StepBaker.h"
#include "plume/cache/TiledBake.h"
#include "plume/cache/Workspace.h"
#include "plume/ingest/H5PartWriter.h"

using namespace plume;

namespace {

// Clumps along x (so slabs along x are uneven), one NaN row, one particle far beyond the rest
// (an outlier of the extent), sorted in space like many simulation files.
std::string writeClumps(const test::TempDir& dir, std::size_t n = 30000) {
    const std::string path = dir.file("clumps.h5part");
    ingest::H5PartWriter w(path);
    w.setFileAttribute("SeedVolume", 0.5);
    std::mt19937 rng(5);
    std::normal_distribution<double> g(0.0, 0.08);
    for (std::size_t s = 0; s < 2; ++s) {
        std::vector<double> xyz;
        for (std::size_t i = 0; i < n; ++i) {
            const double cx = -0.9 + 0.3 * double(i * 7 / n) + 0.05 * double(s);
            xyz.insert(xyz.end(), {cx + g(rng), 0.2 * std::sin(3 * cx) + g(rng), g(rng)});
        }
        xyz[3 * 100] = NAN;
        xyz.insert(xyz.end(), {40.0, 0.0, 0.0});
        std::vector<std::int64_t> ids(xyz.size() / 3);
        for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::int64_t(1000 + i);
        w.writeStep(s, 0.5 * double(s), std::span<const double>(xyz), ids, {});
    }
    w.commit();
    return path;
}

kernels::KdeBlocks untiled(const ingest::Dataset& ds, const ingest::BakePlan& plan, bool gradient) {
    std::vector<float> xyz;
    ingest::bakeInput(ds.readStep(0), plan, xyz);
    kernels::KdeBlocks b =
        kernels::bake(kernels::Backend::Tbb, xyz, plan.settings(gradient)).blocks;
    b.sortBlocks();
    return b;
}

void expectSameGrid(const kernels::KdeBlocks& a, const kernels::KdeBlocks& b) {
    ASSERT_EQ(a.origins, b.origins);
    ASSERT_EQ(a.density.size(), b.density.size());
    ASSERT_EQ(a.gradient.size(), b.gradient.size());
    const double tol = 1e-5 * a.maxDensity;  // the backends' tolerance (Bake.h)
    double worst = 0;
    for (std::size_t v = 0; v < a.density.size(); ++v)
        worst = std::max(worst, double(std::fabs(a.density[v] - b.density[v])));
    EXPECT_LE(worst, tol);
    for (std::size_t v = 0; v < a.gradient.size(); ++v)
        ASSERT_NEAR(a.gradient[v], b.gradient[v], 1e-4 * (1 + std::fabs(a.gradient[v])));
    EXPECT_NEAR(a.maxDensity, b.maxDensity, tol);
    EXPECT_EQ(a.activeVoxels, b.activeVoxels);
}

}  // namespace

TEST(TiledBake, TinySlabsGiveTheUntiledGrid) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeClumps(dir));
    const auto plan = ingest::planBake(ds);
    for (const bool gradient : {false, true}) {
        const kernels::KdeBlocks whole = untiled(ds, plan, gradient);
        ASSERT_GT(whole.blockCount(), 20u);
        // A slab share of a few hundred KiB: many slabs, each with its halo of r.
        const cache::TiledBake t =
            cache::bakeBounded(ds, 0, plan, plan.settings(gradient), kernels::Backend::Tbb, 0,
                               "--memory", gradient ? 3e6 : 1e6);
        EXPECT_GT(t.stats.tiles, 2u) << "tiny slabs";
        EXPECT_EQ(t.stats.passes, t.stats.tiles + 1) << "a counting pass, then one per slab";
        EXPECT_EQ(t.step.count, 30000u) << "the NaN row dropped, the far particle kept";
        EXPECT_EQ(t.step.droppedNonFinite, 1u);
        expectSameGrid(whole, t.baked.blocks);
    }
}

TEST(TiledBake, OneSlabWhenItFitsAndTheSameGrid) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeClumps(dir));
    const auto plan = ingest::planBake(ds);
    const cache::TiledBake t =
        cache::bakeBounded(ds, 0, plan, plan.settings(false), kernels::Backend::Tbb, 1e9);
    EXPECT_EQ(t.stats.tiles, 1u);
    EXPECT_EQ(t.stats.passes, 2u);
    kernels::KdeBlocks b = t.baked.blocks;
    b.sortBlocks();
    expectSameGrid(untiled(ds, plan, false), b);
}

TEST(TiledBake, ASlabThatCannotFitIsRefusedNamingTheFlag) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeClumps(dir));
    const auto plan = ingest::planBake(ds);
    try {
        cache::bakeBounded(ds, 0, plan, plan.settings(false), kernels::Backend::Tbb, 64e3);
        ADD_FAILURE() << "a 64 kB bound accepted";
    } catch (const plume::Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("one slab of 8 voxels holds"), std::string::npos) << m;
        EXPECT_NE(m.find("raise --memory"), std::string::npos) << m;
    }
}

TEST(TiledBake, TheBakerStreamsOnlyWhatExceedsItsBound) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeClumps(dir));
    const auto plan = ingest::planBake(ds);
    cache::StepBakerOptions held{{}, kernels::Backend::Tbb};
    cache::StepBakerOptions bounded = held;
    // Below what the held bake would take (rows, copies and the plan's grid estimate).
    bounded.memoryBytes = 0.6 * cache::heldBakeBytes(30001, plan, false);
    cache::StepBaker a(ds, plan, held, nullptr), b(ds, plan, bounded, nullptr);
    const cache::StepOutcome ha = a.get(0), hb = b.get(0);
    EXPECT_FALSE(ha.bounded);
    ASSERT_TRUE(hb.bounded);
    EXPECT_GE(hb.bounded->tiles, 1u);
    EXPECT_EQ(hb.bounded->passes, hb.bounded->tiles + 1);
    EXPECT_EQ(ha.particles, hb.particles);
    EXPECT_EQ(ha.dropped, hb.dropped);
    EXPECT_DOUBLE_EQ(ha.step.meta.time, hb.step.meta.time);
    kernels::KdeBlocks x = ha.step.blocks;
    x.sortBlocks();
    expectSameGrid(x, hb.step.blocks);
    // Particles need the rows held: such a request is never streamed.
    cache::StepBakerOptions withParticles = bounded;
    withParticles.products.particles = cache::ParticleRequest{};
    cache::StepBaker c(ds, plan, withParticles, nullptr);
    EXPECT_FALSE(c.get(0).bounded);
}

TEST(TiledBake, TheStreamedExtentIsTheHeldOne) {
    test::TempDir dir;
    const std::string path = writeClumps(dir);
    const auto held = ingest::Dataset::open(path);
    ingest::OpenOptions o;
    o.streamExtentAboveRows = 0;  // every step streamed
    const auto streamed = ingest::Dataset::open(path, o);
    for (std::size_t i = 0; i < 2; ++i) {
        const ingest::Extent a = held.stepExtent(i), b = streamed.stepExtent(i);
        EXPECT_EQ(a.count, b.count);
        EXPECT_EQ(a.full.lo, b.full.lo);
        EXPECT_EQ(a.full.hi, b.full.hi);
        EXPECT_EQ(a.box.lo, b.box.lo);
        EXPECT_EQ(a.box.hi, b.box.hi);
        EXPECT_EQ(a.outliers, 1u);
        EXPECT_EQ(b.outliers, 1u);
        ASSERT_EQ(a.outlierIds.size(), 1u);
        ASSERT_EQ(b.outlierIds.size(), 1u);
        EXPECT_EQ(a.outlierIds[0], 1000 + 30000) << "named by its id";
        EXPECT_EQ(b.outlierIds[0], 29999) << "named by its position (the NaN row dropped)";
        EXPECT_FALSE(b.idsFromFile);
    }
    // The plan is the same either way.
    const auto pa = ingest::planBake(held), pb = ingest::planBake(streamed);
    EXPECT_EQ(pa.radius, pb.radius);
    EXPECT_EQ(pa.frameOrigin, pb.frameOrigin);
}

TEST(TiledBake, AGridBeyondTheLimitRefusesAtTheFirstBakeNotWhenCached) {
    test::TempDir dir;
    const std::string path = writeClumps(dir);
    const std::string root = dir.file("cache");
    {  // baked without a limit
        cache::Workspace ws({path, {}, root, kernels::Backend::Tbb});
        ws.plan({});
        cache::StepBaker b = ws.baker({});
        b.get(0);
        b.get(1);
    }
    ingest::BakePlanOptions tight;
    tight.maxGridBytes = 1000;
    tight.limitFlag = "--memory";
    EXPECT_THROW(ingest::planBake(ingest::Dataset::open(path), tight), plume::Error)
        << "planBake alone still refuses";
    cache::Workspace ws({path, {}, root, kernels::Backend::Tbb});
    const ingest::BakePlan& plan = ws.plan(tight);
    EXPECT_NE(plan.gridProblem.find("raise --memory"), std::string::npos) << plan.gridProblem;
    cache::StepBaker cached = ws.baker({});
    EXPECT_TRUE(cached.get(1).fromDisk) << "in the cache: no bake, no refusal";
    cache::StepBaker forced = ws.baker({}, true);
    try {
        forced.get(0);
        ADD_FAILURE() << "a bake beyond the limit accepted";
    } catch (const plume::Error& e) {
        EXPECT_NE(std::string(e.what()).find("the first step's grid would need up to"),
                  std::string::npos)
            << e.what();
    }
}

TEST(TiledBake, TheFirstStepsExtentIsKeptInTheCacheAndTrustedOnlyWhenValid) {
    test::TempDir dir;
    const std::string path = writeClumps(dir);
    const std::string root = dir.file("cache");
    ingest::Extent read;
    {
        cache::Workspace ws({path, {}, root, kernels::Backend::Tbb});
        read = ws.plan({}).extent;
    }
    cache::DiskCache disk(root);
    const auto source = ingest::Dataset::open(path).source();
    const auto kept = disk.loadExtent(source, 0);
    ASSERT_TRUE(kept) << "recorded by the first plan";
    EXPECT_EQ(kept->box.lo, read.box.lo);
    EXPECT_EQ(kept->full.hi, read.full.hi);
    EXPECT_EQ(kept->outlierIds, read.outlierIds);
    EXPECT_EQ(kept->outliers, read.outliers);
    EXPECT_FALSE(disk.loadExtent(source, 1)) << "only the plan's step";
    // The next plan takes the recorded extent instead of reading the step: a record made
    // to differ shows which one it used.
    ingest::Extent marked = *kept;
    marked.box.hi.x += 0.5;
    disk.storeExtent(source, 0, marked);
    {
        cache::Workspace ws({path, {}, root, kernels::Backend::Tbb});
        EXPECT_FALSE(ws.dataset().knowsFirstStepExtent());
        EXPECT_EQ(ws.plan({}).extent.box.hi.x, marked.box.hi.x);
    }
    // A damaged record is not trusted: the step is read again, and the record rewritten.
    const auto file = std::filesystem::path(root) /
                      std::filesystem::path(disk.folder(source, {})).parent_path().filename() /
                      "extent-step000000.rec";
    ASSERT_TRUE(std::filesystem::exists(file));
    {
        std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(4);
        f.put('\x7f');
    }
    EXPECT_FALSE(disk.loadExtent(source, 0));
    {
        cache::Workspace ws({path, {}, root, kernels::Backend::Tbb});
        EXPECT_EQ(ws.plan({}).extent.box.hi.x, read.box.hi.x);
    }
    EXPECT_TRUE(disk.loadExtent(source, 0));
}
