// SPDX-License-Identifier: MIT
// The disk cache and the on-demand baker: round trips, only-what-was-asked, damaged, stale and
// foreign entries, concurrent writers, and the normalisation index.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <thread>

#include <sys/stat.h>

#include "TestFiles.h"
#include "plume/Error.h"
#include "plume/Version.h"
#include "plume/cache/DiskCache.h"
#include "plume/cache/StepBaker.h"
#include "plume/ingest/H5PartWriter.h"

namespace fs = std::filesystem;
using namespace plume;

namespace {

// A small sequence: `steps` steps of a random cloud drifting along x, with a SeedVolume.
std::string writeSequence(const test::TempDir& dir, std::size_t steps, std::size_t n,
                          const std::string& name = "seq.h5part", std::uint32_t seed = 1) {
    return test::writeRandomCloud(dir.file(name), steps, n, seed, 0.05f);
}

void expectSameBlocks(kernels::KdeBlocks a, kernels::KdeBlocks b) {
    a.sortBlocks(), b.sortBlocks();
    ASSERT_EQ(a.origins, b.origins);
    ASSERT_EQ(a.density, b.density);
    ASSERT_EQ(a.gradient, b.gradient);
    EXPECT_EQ(a.activeVoxels, b.activeVoxels);
    EXPECT_FLOAT_EQ(float(a.maxDensity), float(b.maxDensity));
}

struct Fixture {
    test::TempDir dir;
    std::string file;
    ingest::Dataset ds;
    ingest::BakePlan plan;
    cache::DiskCache disk;
    Fixture(std::size_t steps = 3, std::size_t n = 2000)
        : file(writeSequence(dir, steps, n)),
          ds(ingest::Dataset::open(file)),
          plan(ingest::planBake(ds, {.k = 4.0})),
          disk(dir.path() / "cache") {}
    cache::StepBaker baker(bool gradient, bool force = false) {
        return cache::StepBaker(ds, plan, {{.gradient = gradient}, kernels::Backend::Tbb, force},
                                &disk);
    }
};

}  // namespace

TEST(BakeCache, StoresAndLoadsAStepExactly) {
    Fixture f;
    auto baker = f.baker(true);
    const cache::StepOutcome first = baker.get(1);
    EXPECT_FALSE(first.fromDisk);
    EXPECT_GT(first.bytesWritten, 0u);
    EXPECT_TRUE(first.step.hasGradient);
    const cache::StepOutcome again = baker.get(1);
    ASSERT_TRUE(again.fromDisk);
    expectSameBlocks(first.step.blocks, again.step.blocks);
    EXPECT_EQ(again.step.meta.step, 1);
    EXPECT_DOUBLE_EQ(again.step.meta.time, 0.1);
    EXPECT_EQ(again.step.meta.radius, f.plan.radius);
    EXPECT_EQ(again.step.meta.voxelSize, f.plan.voxelSize);
    EXPECT_EQ(again.step.meta.k, 4.0);
    EXPECT_EQ(again.step.meta.particles, 2000u);
    EXPECT_EQ(again.step.meta.version, plume::versionString());
    EXPECT_EQ(again.step.frame.origin, f.plan.frameOrigin);
    EXPECT_GT(again.step.meta.maxDensity, 0.0);
    // No temporary files are left behind.
    for (const auto& e : fs::directory_iterator(f.disk.folder(f.ds.source(), baker.params())))
        EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(BakeCache, NoGradientIsComputedOrStoredUnlessAsked) {
    Fixture f;
    auto baker = f.baker(false);
    const cache::StepOutcome o = baker.get(0);
    EXPECT_FALSE(o.step.hasGradient);
    EXPECT_TRUE(o.step.blocks.gradient.empty());
    EXPECT_TRUE(f.disk.contains(f.ds.source(), baker.params(), 0, cache::Product::Density));
    EXPECT_FALSE(f.disk.contains(f.ds.source(), baker.params(), 0, cache::Product::Gradient));
}

TEST(BakeCache, AGradientAskedForLaterDoesNotRewriteTheDensity) {
    Fixture f;
    auto densityOnly = f.baker(false);
    densityOnly.get(2);
    const fs::path d =
        f.disk.entryPath(f.ds.source(), densityOnly.params(), 2, cache::Product::Density);
    struct stat before {};
    ASSERT_EQ(::stat(d.c_str(), &before), 0);
    const std::string bytes = [&] {
        std::ifstream in(d, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    }();

    auto withGradient = f.baker(true);
    const cache::StepOutcome o = withGradient.get(2);
    EXPECT_FALSE(o.fromDisk);
    EXPECT_TRUE(f.disk.contains(f.ds.source(), withGradient.params(), 2, cache::Product::Gradient));
    struct stat after {};
    ASSERT_EQ(::stat(d.c_str(), &after), 0);
    EXPECT_EQ(before.st_ino, after.st_ino);  // not replaced by a rename
    std::ifstream in(d, std::ios::binary);
    EXPECT_EQ(bytes, std::string(std::istreambuf_iterator<char>(in), {}));
    EXPECT_TRUE(withGradient.get(2).fromDisk);
}

TEST(BakeCache, DamagedEntriesAreReportedAndRebaked) {
    Fixture f;
    auto baker = f.baker(false);
    const cache::StepOutcome good = baker.get(0);
    const fs::path d = f.disk.entryPath(f.ds.source(), baker.params(), 0, cache::Product::Density);
    const auto size = fs::file_size(d);
    for (const std::string damage : {"truncate", "flip", "empty", "garbage"}) {
        SCOPED_TRACE(damage);
        {
            std::string bytes;
            {
                std::ifstream in(d, std::ios::binary);
                bytes.assign(std::istreambuf_iterator<char>(in), {});
            }
            if (damage == "truncate") bytes.resize(size / 2);
            if (damage == "flip") bytes[size - 200] = char(bytes[size - 200] ^ 0x5a);
            if (damage == "empty") bytes.clear();
            if (damage == "garbage") bytes.assign(size, 'x');
            std::ofstream out(d, std::ios::binary | std::ios::trunc);
            out << bytes;
        }
        std::vector<std::string> warnings;
        EXPECT_FALSE(f.disk.load(f.ds.source(), baker.params(), 0, false, &warnings).has_value());
        ASSERT_EQ(warnings.size(), 1u);
        EXPECT_NE(warnings[0].find(d.string()), std::string::npos) << warnings[0];
        const cache::StepOutcome rebaked = baker.get(0);
        EXPECT_FALSE(rebaked.fromDisk);
        ASSERT_EQ(rebaked.warnings.size(), 1u);
        expectSameBlocks(good.step.blocks, rebaked.step.blocks);
        EXPECT_TRUE(baker.get(0).fromDisk);  // the rebake replaced the damaged file
    }
}

TEST(BakeCache, EntriesOfAnotherSourceOrStepAreRefused) {
    Fixture f;
    auto baker = f.baker(false);
    baker.get(0);
    baker.get(1);
    const auto p = baker.params();
    const fs::path s0 = f.disk.entryPath(f.ds.source(), p, 0, cache::Product::Density);
    const fs::path s1 = f.disk.entryPath(f.ds.source(), p, 1, cache::Product::Density);
    fs::copy_file(s1, s0,
                  fs::copy_options::overwrite_existing);  // step 1's grid under step 0's name
    std::vector<std::string> warnings;
    EXPECT_FALSE(f.disk.load(f.ds.source(), p, 0, false, &warnings));
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("holds step 1"), std::string::npos) << warnings[0];

    ingest::SourceIdentity other = f.ds.source();
    other.size += 1;  // the file changed: a different key, a different folder
    EXPECT_NE(f.disk.folder(other, p), f.disk.folder(f.ds.source(), p));
    fs::create_directories(f.disk.folder(other, p));
    fs::copy_file(s1, f.disk.entryPath(other, p, 1, cache::Product::Density));
    warnings.clear();
    EXPECT_FALSE(f.disk.load(other, p, 1, false, &warnings));
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("another source"), std::string::npos) << warnings[0];
}

TEST(BakeCache, ParametersChangeTheKeyAndNothingElseDoes) {
    Fixture f;
    const auto src = f.ds.source();
    cache::DensityParams a{f.plan.radius, f.plan.voxelSize, f.plan.frameOrigin};
    cache::DensityParams b = a;
    b.voxelSize *= 0.5;
    cache::DensityParams c = a;
    c.radius = std::nextafter(c.radius, 1.0);
    EXPECT_NE(f.disk.folder(src, a), f.disk.folder(src, b));
    EXPECT_NE(f.disk.folder(src, a), f.disk.folder(src, c));
    EXPECT_EQ(f.disk.folder(src, a), f.disk.folder(src, a));
    // Density and gradient of one step are separate files.
    EXPECT_NE(f.disk.entryPath(src, a, 3, cache::Product::Density),
              f.disk.entryPath(src, a, 3, cache::Product::Gradient));
}

TEST(BakeCache, ConcurrentWritersLeaveOneValidFile) {
    Fixture f;
    auto baker = f.baker(true);
    const cache::StepOutcome o = baker.get(1);
    const auto p = baker.params();
    const auto src = f.ds.source();
    std::vector<std::thread> writers;
    for (int t = 0; t < 4; ++t)
        writers.emplace_back([&] {
            for (int i = 0; i < 3; ++i) cache::DiskCache(f.disk.root()).store(src, p, 3, o.step);
        });
    for (auto& t : writers) t.join();
    const auto loaded = f.disk.load(src, p, 1, true);
    ASSERT_TRUE(loaded);
    expectSameBlocks(o.step.blocks, loaded->blocks);
    for (const auto& e : fs::directory_iterator(f.disk.folder(src, p)))
        EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(BakeCache, TheIndexKnowsTheMaximumOverAllStepsOnlyOnceAllAreBaked) {
    Fixture f(3);
    auto baker = f.baker(false);
    double m = 0;
    for (std::size_t s = 0; s < 3; ++s) {
        const auto idx = f.disk.index(f.ds.source(), baker.params());
        EXPECT_FALSE(idx.allStepsMax());
        EXPECT_DOUBLE_EQ(idx.seenMax(), m);
        m = std::max(m, baker.get(s).step.meta.maxDensity);
    }
    const auto idx = f.disk.index(f.ds.source(), baker.params());
    ASSERT_TRUE(idx.allStepsMax());
    EXPECT_DOUBLE_EQ(*idx.allStepsMax(), m);
    EXPECT_EQ(idx.stepCount, 3u);
}

TEST(BakeCache, AnEmptyStepBakesToAnEmptyGridWithMaximumZero) {
    test::TempDir dir;
    const std::string path = dir.file("empty.h5part");
    {
        ingest::H5PartWriter w(path);
        std::vector<float> xyz = {0.1f, 0.2f, 0.3f, 0.5f, 0.5f, 0.5f};
        w.writeStep(0, 0.0, std::span<const float>(xyz), {});
        w.writeStep(1, 1.0, std::span<const float>(), {});
        w.commit();
    }
    const auto ds = ingest::Dataset::open(path);
    cache::DiskCache disk(dir.path() / "cache");
    cache::StepBaker baker(ds, ingest::planBake(ds), {{.gradient = true}, kernels::Backend::Tbb},
                           &disk);
    const auto o = baker.get(1);
    EXPECT_EQ(o.step.blocks.blockCount(), 0u);
    EXPECT_EQ(o.step.meta.maxDensity, 0.0);
    const auto again = baker.get(1);
    ASSERT_TRUE(again.fromDisk);
    EXPECT_EQ(again.step.blocks.blockCount(), 0u);
    EXPECT_EQ(again.step.meta.maxDensity, 0.0);
}

TEST(BakeCache, ADeferredStoreWritesNothingUntilAskedThenLoadsTheSame) {
    Fixture f;
    cache::StepBakerOptions o{{.gradient = true}, kernels::Backend::Tbb};
    o.deferStore = true;
    cache::StepBaker baker(f.ds, f.plan, o, &f.disk);
    const cache::StepOutcome out = baker.get(0);
    ASSERT_TRUE(out.pendingStore);
    EXPECT_TRUE(out.pendingStore->writeDensity);
    EXPECT_EQ(out.bytesWritten, 0u);
    EXPECT_FALSE(f.disk.contains(f.ds.source(), baker.params(), 0, cache::Product::Density));
    EXPECT_GT(baker.store(out.step, *out.pendingStore), 0u);
    EXPECT_TRUE(f.disk.contains(f.ds.source(), baker.params(), 0, cache::Product::Gradient));
    const cache::StepOutcome again = f.baker(true).get(0);
    EXPECT_TRUE(again.fromDisk);
    expectSameBlocks(again.step.blocks, out.step.blocks);
}
