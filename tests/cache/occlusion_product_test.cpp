// SPDX-License-Identifier: MIT
// Ambient occlusion as a cached product (issue 8): nothing AO-related computed, stored or resident
// when the scene leaves it off; with it on, computed once, stored atomically, loaded back equal,
// counted in the step's bytes; a damaged entry is reported and recomputed; in the particle modes
// a density is baked for the AO alone and not kept.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "TestFiles.h"
#include "plume/cache/DiskCache.h"
#include "plume/cache/OcclusionProduct.h"
#include "plume/cache/StepBaker.h"
#include "plume/cache/StepBakerSource.h"
#include "plume/cache/StepCache.h"
#include "plume/ingest/H5PartWriter.h"

namespace fs = std::filesystem;
using namespace plume;

namespace {

// One step: a ball of 3000 particles at a large offset, and one far from it.
std::string writeBall(const test::TempDir& dir) {
    const std::string path = dir.file("ball.h5part");
    ingest::H5PartWriter w(path);
    w.setFileAttribute("SeedVolume", 4.19);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> xyz;
    while (xyz.size() < 3 * 3000) {
        const double x = u(rng), y = u(rng), z = u(rng);
        if (x * x + y * y + z * z <= 1) xyz.insert(xyz.end(), {1e6 + x, y, z});
    }
    xyz.insert(xyz.end(), {1e6 + 6, 0, 0});
    std::vector<std::int64_t> ids(xyz.size() / 3);
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::int64_t(i);
    w.writeStep(0, 0.0, std::span<const double>(xyz), ids, {});
    w.commit();
    return path;
}

std::size_t aoFiles(const fs::path& p) {
    std::size_t n = 0;
    if (fs::exists(p))
        for (const auto& e : fs::recursive_directory_iterator(p))
            n += e.is_regular_file() &&
                 e.path().filename().string().find(".ao-") != std::string::npos;
    return n;
}

cache::OcclusionParams aoParams(const ingest::BakePlan& plan) {
    cache::OcclusionParams p;
    p.samples = 16;
    p.distance = plan.radius;
    p.extinction = kernels::sphereExtinction(plan.radius, 0.5 * plan.radius / plan.k);
    return p;
}

}  // namespace

TEST(OcclusionProduct, OffMeansNothingComputedStoredOrResident) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeBall(dir));
    const auto plan = ingest::planBake(ds);
    cache::DiskCache disk(dir.path() / "cache");
    cache::StepBaker baker(ds, plan, {{}, kernels::Backend::Tbb}, &disk);
    const auto out = baker.get(0);
    EXPECT_EQ(baker.densityBakes(), 1u);
    EXPECT_EQ(baker.occlusionBakes(), 0u);
    EXPECT_EQ(baker.occlusionDensityBakes(), 0u);
    EXPECT_FALSE(out.step.occlusion);
    EXPECT_EQ(out.occlusionSeconds, 0.0);
    EXPECT_EQ(aoFiles(disk.root()), 0u);
}

TEST(OcclusionProduct, VolumeModeComputesOnceStoresAndLoadsBack) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeBall(dir));
    const auto plan = ingest::planBake(ds);
    cache::DiskCache disk(dir.path() / "cache");
    cache::StepBakerOptions o{{}, kernels::Backend::Tbb};
    o.products.occlusion = aoParams(plan);
    std::size_t withoutAo = 0;
    {
        cache::StepBaker plain(ds, plan, {{}, kernels::Backend::Tbb}, nullptr);
        withoutAo = plain.get(0).step.bytes();
    }
    kernels::OcclusionGrid first;
    {
        cache::StepBaker baker(ds, plan, o, &disk);
        const auto out = baker.get(0);
        EXPECT_EQ(baker.occlusionBakes(), 1u);
        EXPECT_EQ(baker.occlusionDensityBakes(), 0u) << "the step's own density serves";
        ASSERT_TRUE(out.step.occlusion);
        first = *out.step.occlusion;
        EXPECT_FALSE(first.empty());
        EXPECT_EQ(out.step.bytes(), withoutAo + first.bytes() - sizeof(kernels::OcclusionGrid));
        // Inside the ball strongly occluded, the far particle not at all.
        const auto& origin = out.step.frame.origin;
        EXPECT_GT(kernels::occlusionAt(first, {1e6, 0, 0}), 0.5f) << origin[0];
        EXPECT_LT(kernels::occlusionAt(first, {1e6 + 6, 0, 0}), 0.03f);
        EXPECT_EQ(aoFiles(disk.root()), 1u);
    }
    {  // a second baker: density and AO from disk, nothing computed
        cache::StepBaker again(ds, plan, o, &disk);
        const auto out = again.get(0);
        EXPECT_TRUE(out.fromDisk);
        EXPECT_EQ(again.densityBakes(), 0u);
        EXPECT_EQ(again.occlusionBakes(), 0u);
        ASSERT_TRUE(out.step.occlusion);
        EXPECT_EQ(out.step.occlusion->origins, first.origins);
        EXPECT_EQ(out.step.occlusion->values, first.values);
    }
    {  // other AO parameters: another entry, the density still from disk
        cache::StepBakerOptions o2 = o;
        o2.products.occlusion->samples = 8;
        cache::StepBaker other(ds, plan, o2, &disk);
        const auto out = other.get(0);
        EXPECT_EQ(other.densityBakes(), 0u);
        EXPECT_EQ(other.occlusionBakes(), 1u);
        EXPECT_TRUE(out.step.occlusion);
        EXPECT_EQ(aoFiles(disk.root()), 2u);
    }
    {  // a damaged entry: reported, recomputed, replaced
        const fs::path path =
            cache::occlusionPath(disk, ds.source(), {plan.radius, plan.voxelSize, plan.frameOrigin},
                                 *o.products.occlusion, 0);
        ASSERT_TRUE(fs::exists(path));
        {
            std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
            f.seekp(200);
            f.put('\x7f');
        }
        cache::StepBaker repair(ds, plan, o, &disk);
        const auto out = repair.get(0);
        EXPECT_EQ(repair.occlusionBakes(), 1u);
        bool warned = false;
        for (const auto& w : out.warnings)
            warned |= w.find("unusable AO cache entry") != std::string::npos;
        EXPECT_TRUE(warned);
        ASSERT_TRUE(out.step.occlusion);
        EXPECT_EQ(out.step.occlusion->values, first.values);
    }
}

TEST(OcclusionProduct, ParticleModeBakesADensityForTheAoAloneAndDropsIt) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeBall(dir));
    const auto plan = ingest::planBake(ds);
    cache::DiskCache disk(dir.path() / "cache");
    cache::StepBakerOptions o{{}, kernels::Backend::Tbb};
    o.products.density = false;
    o.products.particles = cache::ParticleRequest{};
    o.products.occlusion = aoParams(plan);
    cache::StepBaker baker(ds, plan, o, &disk);
    const auto out = baker.get(0);
    EXPECT_EQ(baker.densityBakes(), 0u);
    EXPECT_EQ(baker.occlusionDensityBakes(), 1u);
    EXPECT_EQ(baker.occlusionBakes(), 1u);
    EXPECT_EQ(out.step.blocks.blockCount(), 0u) << "the AO's density is not resident";
    ASSERT_TRUE(out.step.occlusion);
    EXPECT_DOUBLE_EQ(out.step.occlusion->frame.voxelSize, 2 * plan.voxelSize);
    EXPECT_GT(kernels::occlusionAt(*out.step.occlusion, {1e6, 0, 0}), 0.5f);
    // Per-particle AO, 1 byte each, from the particle product's offsets.
    ASSERT_TRUE(out.step.particles);
    std::vector<std::uint8_t> perParticle(out.step.particles->count);
    kernels::occlusionAtPoints(*out.step.occlusion, plan.frameOrigin, out.step.particles->xyz,
                               perParticle);
    EXPECT_LT(perParticle.back(), 8) << "the far particle";
    EXPECT_EQ(aoFiles(disk.root()), 1u);
    cache::StepBaker again(ds, plan, o, &disk);
    const auto back = again.get(0);
    EXPECT_EQ(again.occlusionDensityBakes(), 0u);
    EXPECT_EQ(again.occlusionBakes(), 0u);
    ASSERT_TRUE(back.step.occlusion);
    EXPECT_EQ(back.step.occlusion->values, out.step.occlusion->values);
}

TEST(OcclusionProduct, StreamsThroughTheCacheAndCountsInItsBudget) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeBall(dir));
    const auto plan = ingest::planBake(ds);
    cache::DiskCache disk(dir.path() / "cache");
    cache::StepBakerOptions o{{}, kernels::Backend::Tbb};
    o.products.occlusion = aoParams(plan);
    for (int pass = 0; pass < 2; ++pass) {  // baked, then from disk through the I/O threads
        cache::StepBakerSource source(ds, plan, o, &disk);
        cache::StepCache steps(source, {});
        steps.request(0);
        const cache::StepView v = steps.waitFor(0, std::chrono::seconds(30));
        ASSERT_EQ(v.state, cache::StepView::State::Ready) << v.error;
        ASSERT_TRUE(v.data->occlusion) << "pass " << pass;
        EXPECT_FALSE(v.data->occlusion->empty());
        EXPECT_EQ(source.baker().occlusionBakes(), pass == 0 ? 1u : 0u);
        EXPECT_GE(steps.stats().residentBytes, v.data->bytes());
    }
}
