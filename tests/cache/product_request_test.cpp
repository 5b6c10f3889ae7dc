// SPDX-License-Identifier: MIT
// Products as a type (issue 14): a request is a comparable set, the baker makes exactly its
// products and accounts for each one's bytes, one workspace serves every command.
#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "TestFiles.h"
#include "plume/Error.h"
#include "plume/cache/StepBaker.h"
#include "plume/cache/StepBakerSource.h"
#include "plume/cache/Workspace.h"
#include "plume/ingest/H5PartWriter.h"

namespace fs = std::filesystem;
using namespace plume;
using cache::ProductKind;
using cache::ProductRequest;

namespace {

std::string writeCloud(const test::TempDir& dir, std::size_t n, std::size_t steps = 3) {
    const std::string path = dir.file("cloud.h5part");
    ingest::H5PartWriter w(path);
    w.setFileAttribute("SeedVolume", 1.0);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> xyz(3 * n);
    std::vector<float> speed(n);
    std::vector<std::int64_t> ids(n);
    for (std::size_t s = 0; s < steps; ++s) {
        for (std::size_t i = 0; i < n; ++i) {
            ids[i] = std::int64_t(i);
            for (int a = 0; a < 3; ++a) xyz[3 * i + std::size_t(a)] = u(rng) + 0.01 * double(s);
            speed[i] = float(u(rng));
        }
        const ingest::H5PartWriter::Field fields[] = {{"speed", 1, speed}};
        w.writeStep(s, double(s), std::span<const double>(xyz), ids, fields);
    }
    w.commit();
    return path;
}

cache::OcclusionParams ao() {
    cache::OcclusionParams p;
    p.samples = 8;
    p.distance = 0.3;
    p.extinction = 4;
    return p;
}

}  // namespace

TEST(ProductRequest, ComparesAsASet) {
    ProductRequest a, b;
    EXPECT_EQ(a, b);
    b.particles = cache::ParticleRequest{"speed", "", ""};
    EXPECT_NE(a, b);
    a.particles = cache::ParticleRequest{"speed", "", ""};
    EXPECT_EQ(a, b);
    a.occlusion = ao();
    b.occlusion = ao();
    EXPECT_EQ(a, b);
    b.occlusion->samples = 16;  // another AO is another product
    EXPECT_NE(a, b);
    b.occlusion = ao();
    b.arrows = cache::ArrowParams{};
    EXPECT_NE(a, b);
}

TEST(ProductRequest, KindsInBakeOrderAndDescribed) {
    ProductRequest r;
    r.gradient = true;
    r.particles = cache::ParticleRequest{"speed", "", ""};
    r.occlusion = ao();
    const std::vector<ProductKind> want{ProductKind::Density, ProductKind::Gradient,
                                        ProductKind::Particles, ProductKind::Occlusion};
    EXPECT_EQ(r.kinds(), want);
    EXPECT_TRUE(r.has(ProductKind::Gradient));
    EXPECT_FALSE(r.has(ProductKind::Arrows));
    EXPECT_EQ(r.describe(),
              "density + gradient + particles (colour speed) + ambient occlusion (8 samples)");
    EXPECT_EQ(ProductRequest{.density = false}.describe(), "nothing");
    EXPECT_FALSE(r.problem());
}

TEST(ProductRequest, AGradientWithoutItsDensityIsRefused) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeCloud(dir, 200));
    const auto plan = ingest::planBake(ds, {.k = 4.0});
    const ProductRequest r{.density = false, .gradient = true};
    ASSERT_TRUE(r.problem());
    try {
        cache::StepBaker b(ds, plan, {r, kernels::Backend::Tbb}, nullptr);
        FAIL() << "accepted a gradient without a density";
    } catch (const plume::Error& e) {
        EXPECT_NE(std::string(e.what()).find("gradient"), std::string::npos) << e.what();
    }
}

TEST(StepProducts, EachProductsBytesAddUpToTheSteps) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeCloud(dir, 2000));
    const auto plan = ingest::planBake(ds, {.k = 6.0});
    ProductRequest r{
        .gradient = true, .particles = cache::ParticleRequest{"speed", "", ""}, .occlusion = ao()};
    cache::StepBaker baker(ds, plan, {r, kernels::Backend::Tbb}, nullptr);
    const cache::StepOutcome o = baker.get(1);
    ASSERT_TRUE(o.step.particles && o.step.occlusion);
    std::size_t sum = 0;
    const auto parts = baker.productBytes(o.step);
    ASSERT_EQ(parts.size(), 3u);  // density (with its gradient), particles, AO
    EXPECT_EQ(parts[0].first, ProductKind::Density);
    for (const auto& [kind, bytes] : parts) {
        EXPECT_GT(bytes, 0u) << cache::productKindName(kind);
        sum += bytes;
    }
    EXPECT_EQ(sum + sizeof(cache::BakedStep), o.step.bytes());
    const std::vector<std::string> keys = baker.productKeys();
    ASSERT_EQ(keys.size(), 3u);
    EXPECT_EQ(keys[1], "");  // the particles are not kept on disk: the HDF5 file is their cache
    EXPECT_EQ(keys[2].rfind("ao-", 0), 0u) << keys[2];
}

TEST(StepProducts, ADensityOnDiskIsNotRebakedForTheProductsThatNeedOnlyIt) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeCloud(dir, 2000));
    const auto plan = ingest::planBake(ds, {.k = 6.0});
    cache::DiskCache disk(dir.path() / "cache");
    { cache::StepBaker(ds, plan, {{}, kernels::Backend::Tbb}, &disk).get(0); }
    // The AO of a density already on disk: computed from it, nothing read or baked again.
    cache::StepBaker withAo(ds, plan, {{.occlusion = ao()}, kernels::Backend::Tbb}, &disk);
    const cache::StepOutcome o = withAo.get(0);
    EXPECT_TRUE(o.fromDisk);
    EXPECT_EQ(withAo.densityBakes(), 0u);
    EXPECT_EQ(withAo.occlusionBakes(), 1u);
    ASSERT_TRUE(o.step.occlusion);
    EXPECT_EQ(o.step.meta.step, 0);
    // And then everything from disk.
    cache::StepBaker again(ds, plan, {{.occlusion = ao()}, kernels::Backend::Tbb}, &disk);
    EXPECT_TRUE(again.get(0).fromDisk);
    EXPECT_EQ(again.occlusionBakes(), 0u);
}

TEST(StepProducts, DeferredStoreWritesEveryComputedProductLater) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeCloud(dir, 1500));
    const auto plan = ingest::planBake(ds, {.k = 6.0});
    cache::DiskCache disk(dir.path() / "cache");
    cache::StepBaker baker(ds, plan, {{.occlusion = ao()}, kernels::Backend::Tbb, false, true},
                           &disk);
    const cache::StepOutcome o = baker.get(2);
    ASSERT_TRUE(o.pendingStore);
    EXPECT_EQ(o.bytesWritten, 0u);
    const cache::DensityParams p = baker.params();
    EXPECT_FALSE(disk.contains(ds.source(), p, 2, cache::Product::Density));
    EXPECT_GT(baker.store(o.step, *o.pendingStore), 0u);
    EXPECT_TRUE(disk.contains(ds.source(), p, 2, cache::Product::Density));
    cache::StepBaker again(ds, plan, {{.occlusion = ao()}, kernels::Backend::Tbb}, &disk);
    EXPECT_TRUE(again.get(2).fromDisk);
    EXPECT_EQ(again.occlusionBakes() + again.densityBakes(), 0u);  // both were stored
}

TEST(Workspace, OpensOncePlansAndServesEveryProductSet) {
    test::TempDir dir;
    const std::string file = writeCloud(dir, 1500);
    cache::Workspace ws({file, {}, dir.path() / "cache", kernels::Backend::Tbb});
    EXPECT_THROW((void)ws.plan(), plume::Error);  // not planned yet
    ws.plan({.k = 6.0});
    EXPECT_THROW((void)ws.plan({.k = 6.0}), plume::Error);  // once
    EXPECT_FALSE(ws.allStepsMax());
    cache::StepBaker b = ws.baker({});
    for (std::size_t i = 0; i < ws.dataset().stepCount(); ++i) b.get(i);
    ASSERT_TRUE(ws.allStepsMax());  // every step in the cache: the normalisation reference
    EXPECT_GT(*ws.allStepsMax(), 0.0);
    const std::vector<std::string> h = ws.header({.gradient = true});
    ASSERT_EQ(h.size(), 5u);
    EXPECT_EQ(h[0].rfind("  kernel   r = ", 0), 0u) << h[0];
    EXPECT_EQ(h[4], "  products density + gradient");
    EXPECT_NE(h[3].find((dir.path() / "cache").string()), std::string::npos) << h[3];
}

TEST(Workspace, OneDatasetServesThreadsThatReadAtOnce) {
    test::TempDir dir;
    const std::string file = writeCloud(dir, 3000, 4);
    cache::Workspace ws({file, {}, dir.path() / "cache", kernels::Backend::Tbb});
    const ingest::Dataset& ds = ws.dataset();
    const ingest::ParticleStep want = ds.readStep(3);
    std::vector<int> same(4, 0);
    std::vector<std::thread> readers;
    for (int t = 0; t < 4; ++t)
        readers.emplace_back([&, t] {
            ingest::ParticleStep s;
            bool ok = true;
            for (int k = 0; k < 10; ++k) {
                ds.readStep(3, {}, s);
                ok = ok && s.offsets == want.offsets && s.ids == want.ids;
            }
            same[std::size_t(t)] = ok;
        });
    for (std::thread& r : readers) r.join();
    for (int t = 0; t < 4; ++t) EXPECT_TRUE(same[std::size_t(t)]) << "reader " << t;
}
