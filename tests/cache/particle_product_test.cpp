// SPDX-License-Identifier: MIT
// The particles as a cached product (issue 8): read only when asked for, only the attributes
// asked for, counted in the step's bytes, and in the particle modes no density baked at all.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "TestFiles.h"
#include "plume/Error.h"
#include "plume/cache/DiskCache.h"
#include "plume/cache/StepBaker.h"
#include "plume/cache/StepBakerSource.h"
#include "plume/cache/StepCache.h"
#include "plume/ingest/H5PartWriter.h"

namespace fs = std::filesystem;
using namespace plume;

namespace {

// Two steps of a random cloud at a large offset, with speed, velocity (3) and a tensor (6).
std::string writeParticles(const test::TempDir& dir, std::size_t n) {
    const std::string path = dir.file("particles.h5part");
    ingest::H5PartWriter w(path);
    w.setFileAttribute("SeedVolume", 1.0);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> xyz(3 * n);
    std::vector<float> speed(n), velocity(3 * n), tensor(6 * n);
    std::vector<std::int64_t> ids(n);
    for (std::size_t s = 0; s < 2; ++s) {
        for (std::size_t i = 0; i < n; ++i) {
            ids[i] = std::int64_t(1000 + i);
            for (int a = 0; a < 3; ++a) xyz[3 * i + std::size_t(a)] = 1e6 + u(rng);
            for (int a = 0; a < 3; ++a) velocity[3 * i + std::size_t(a)] = float(u(rng) - 0.5);
            speed[i] = float(std::hypot(velocity[3 * i], velocity[3 * i + 1], velocity[3 * i + 2]));
            const float t[6] = {2, 0, 0, 1, 0, 1};  // xx, xy, xz, yy, yz, zz
            for (int k = 0; k < 6; ++k) tensor[6 * i + std::size_t(k)] = t[k];
        }
        if (s == 1) speed[0] = std::nanf("");
        const ingest::H5PartWriter::Field fields[] = {
            {"speed", 1, speed}, {"velocity", 3, velocity}, {"stress", 6, tensor}};
        w.writeStep(s, 0.5 * double(s), std::span<const double>(xyz), ids, fields);
    }
    w.commit();
    return path;
}

std::size_t filesUnder(const fs::path& p) {
    std::size_t n = 0;
    if (fs::exists(p))
        for (const auto& e : fs::recursive_directory_iterator(p))
            n += e.is_regular_file() && e.path().extension() == ".vdb";
    return n;
}

}  // namespace

TEST(ParticleProduct, SphereModeReadsParticlesAndBakesNoDensity) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeParticles(dir, 500));
    const auto plan = ingest::planBake(ds, {.k = 4.0});
    cache::DiskCache disk(dir.path() / "cache");
    cache::StepBakerOptions o{{}, kernels::Backend::Tbb};
    o.products.density = false;
    o.products.particles = cache::ParticleRequest{"speed", "", ""};
    cache::StepBaker baker(ds, plan, o, &disk);
    const cache::StepOutcome out = baker.get(1);
    EXPECT_EQ(baker.densityBakes(), 0u);
    EXPECT_EQ(baker.particleProducts(), 1u);
    EXPECT_EQ(out.step.blocks.blockCount(), 0u);
    EXPECT_EQ(filesUnder(dir.path() / "cache"), 0u) << "nothing baked, nothing stored";
    ASSERT_TRUE(out.step.particles);
    const cache::ParticleSet& p = *out.step.particles;
    ASSERT_EQ(p.count, 500u);
    EXPECT_EQ(p.ids.front(), 1000);
    EXPECT_EQ(p.colour.size(), 500u);
    EXPECT_TRUE(p.radius.empty());
    EXPECT_TRUE(p.axes.empty());
    EXPECT_EQ(p.nonFinite, 1u);  // the NaN speed: kept (drawn grey), out of the range
    EXPECT_TRUE(std::isnan(p.colour[0]));
    EXPECT_GE(p.colourRange[0], 0.0f);
    EXPECT_LT(p.colourRange[1], 0.87f);
    // Frame-relative positions: small floats around the plan's frame, within [lo, hi].
    for (std::size_t i = 0; i < p.count; ++i)
        for (int a = 0; a < 3; ++a) {
            const float x = p.xyz[3 * i + std::size_t(a)];
            ASSERT_LE(std::abs(x), 2.0f);
            ASSERT_GE(x, p.lo[std::size_t(a)]);
            ASSERT_LE(x, p.hi[std::size_t(a)]);
        }
    EXPECT_GT(p.spacing, 0.0f);
    EXPECT_GE(out.step.bytes(), 500u * (12 + 8 + 4)) << "the budget counts the particles";
}

TEST(ParticleProduct, VectorMagnitudeComponentsAndTensorAxes) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeParticles(dir, 50));
    const auto plan = ingest::planBake(ds, {.k = 4.0});
    cache::StepBakerOptions o{{}, kernels::Backend::Tbb};
    o.products.density = false;
    o.products.particles = cache::ParticleRequest{"velocity", "speed", "stress"};
    cache::StepBaker baker(ds, plan, o, nullptr);
    const cache::ParticleSet p = *baker.get(0).step.particles;
    const ingest::ParticleStep raw = ds.readStep(0, {.attributes = {"speed"}});
    for (std::size_t i = 0; i < p.count; ++i)
        EXPECT_NEAR(p.colour[i], raw.attributes[0].values[i], 1e-6);
    for (std::size_t i = 0; i < p.count; ++i)
        EXPECT_FLOAT_EQ(p.radius[i], raw.attributes[0].values[i]);
    // diag(2, 1, 1): the longest axis (x) is one radius, the others half of it.
    ASSERT_EQ(p.axes.size(), 9u * p.count);
    double len[3];
    for (int c = 0; c < 3; ++c)
        len[c] = std::hypot(p.axes[3 * std::size_t(c)], p.axes[3 * std::size_t(c) + 1],
                            p.axes[3 * std::size_t(c) + 2]);
    std::sort(len, len + 3);
    EXPECT_NEAR(len[0], 0.5, 1e-6);
    EXPECT_NEAR(len[1], 0.5, 1e-6);
    EXPECT_NEAR(len[2], 1.0, 1e-6);

    o.products.particles = cache::ParticleRequest{"velocity[2]", "", ""};
    cache::StepBaker one(ds, plan, o, nullptr);
    const cache::ParticleSet q = *one.get(0).step.particles;
    const ingest::ParticleStep rawv = ds.readStep(0, {.attributes = {"velocity"}});
    for (std::size_t i = 0; i < q.count; ++i)
        EXPECT_EQ(q.colour[i], rawv.attributes[0].values[3 * i + 2]);
}

TEST(ParticleProduct, BadAttributesAreClearErrors) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeParticles(dir, 20));
    const auto plan = ingest::planBake(ds, {.k = 4.0});
    auto fails = [&](cache::ParticleRequest r, const std::string& needle) {
        cache::StepBakerOptions o{{}, kernels::Backend::Tbb};
        o.products.density = false;
        o.products.particles = r;
        cache::StepBaker baker(ds, plan, o, nullptr);
        try {
            baker.get(0);
            ADD_FAILURE() << "no error for " << needle;
        } catch (const plume::Error& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    fails({"nosuch", "", ""}, "nosuch");
    fails({"velocity[3]", "", ""}, "3 components");
    fails({"speed[x]", "", ""}, "speed[x]");
    fails({"", "", "velocity"}, "6 or 9");
}

TEST(ParticleProduct, VolumeModeWithParticlesKeepsTheDiskDensity) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeParticles(dir, 300));
    const auto plan = ingest::planBake(ds, {.k = 4.0});
    cache::DiskCache disk(dir.path() / "cache");
    cache::StepBaker volumeOnly(ds, plan, {{}, kernels::Backend::Tbb}, &disk);
    const cache::StepOutcome v = volumeOnly.get(0);
    EXPECT_FALSE(v.step.particles) << "no particles unless asked for";
    EXPECT_EQ(volumeOnly.particleProducts(), 0u);
    EXPECT_EQ(volumeOnly.densityBakes(), 1u);
    cache::StepBakerOptions o{{}, kernels::Backend::Tbb};
    o.products.particles = cache::ParticleRequest{"speed", "", ""};
    cache::StepBaker both(ds, plan, o, &disk);
    const cache::StepOutcome b = both.get(0);
    EXPECT_EQ(both.densityBakes(), 0u) << "the density came from disk";
    EXPECT_TRUE(b.fromDisk);
    EXPECT_EQ(b.step.blocks.blockCount(), v.step.blocks.blockCount());
    ASSERT_TRUE(b.step.particles);
    EXPECT_EQ(b.step.particles->count, 300u);
}

TEST(ParticleProduct, StreamsThroughTheCacheWithoutDensity) {
    test::TempDir dir;
    const auto ds = ingest::Dataset::open(writeParticles(dir, 400));
    const auto plan = ingest::planBake(ds, {.k = 4.0});
    cache::StepBakerOptions o{{}, kernels::Backend::Tbb};
    o.products.density = false;
    o.products.particles = cache::ParticleRequest{"speed", "", ""};
    cache::StepBakerSource source(ds, plan, o, nullptr);
    cache::StepCache steps(source, {});
    steps.request(0);
    const cache::StepView v = steps.waitFor(0, std::chrono::seconds(30));
    ASSERT_EQ(v.state, cache::StepView::State::Ready) << v.error;
    ASSERT_TRUE(v.data->particles);
    EXPECT_EQ(v.data->particles->count, 400u);
    EXPECT_EQ(source.baker().densityBakes(), 0u);
    EXPECT_GE(steps.stats().residentBytes, 400u * 24);
}
