// SPDX-License-Identifier: MIT
// The streaming cache on real files (the StepBaker source: disk cache, HDF5 read, TBB bake): cold
// then warm playback, a damaged disk entry rebaked during playback, a malformed step shown as
// that step's error while playback goes on, and peak RSS against the budget.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "SyntheticSource.h"
#include "TestFiles.h"
#include "plume/ProcessMemory.h"
#include "plume/cache/StepBakerSource.h"
#include "plume/cache/StepCache.h"
#include "plume/ingest/H5PartWriter.h"

namespace fs = std::filesystem;
using namespace plume;
using cache::StepCache;
using cache::StepView;

namespace {

constexpr std::chrono::milliseconds kHang{300000};  // a hang bound, never a timing assertion

StepView play(StepCache& c, std::size_t step) {
    c.request(step);
    return c.waitFor(step, kHang);
}

// `steps` steps of a random cloud drifting along x, with a SeedVolume.
std::string writeSequence(const test::TempDir& dir, std::size_t steps, std::size_t n) {
    return test::writeRandomCloud(dir.file("seq.h5part"), steps, n, 3, 0.05f);
}

struct Fixture {
    test::TempDir dir;
    std::string file;
    ingest::Dataset ds;
    ingest::BakePlan plan;
    cache::DiskCache disk;
    cache::StepBakerOptions options{{}, kernels::Backend::Tbb};
    explicit Fixture(std::size_t steps = 6, std::size_t n = 3000)
        : file(writeSequence(dir, steps, n)),
          ds(ingest::Dataset::open(file)),
          plan(ingest::planBake(ds, {.k = 4.0})),
          disk(dir.path() / "cache") {}
};

}  // namespace

TEST(StepStream, PlaysColdThroughTheBakeThenWarmFromTheDisk) {
    Fixture f;
    std::vector<double> maxRho;
    {
        cache::StepBakerSource src(f.ds, f.plan, f.options, &f.disk);
        StepCache c(src, {});
        for (std::size_t i = 0; i < 6; ++i) {
            const StepView v = play(c, i);
            ASSERT_EQ(v.state, StepView::State::Ready) << v.error;
            EXPECT_FALSE(v.fromDisk);
            EXPECT_EQ(v.data->meta.step, std::int64_t(i));
            EXPECT_GT(v.data->blocks.activeVoxels, 0u);
            maxRho.push_back(v.data->meta.maxDensity);
        }
        EXPECT_EQ(c.stats().bakes, 6u);
        EXPECT_FALSE(src.lastDevice().empty());
    }
    cache::StepBakerSource src(f.ds, f.plan, f.options, &f.disk);
    StepCache c(src, {});
    for (std::size_t i = 0; i < 6; ++i) {
        const StepView v = play(c, i);
        ASSERT_EQ(v.state, StepView::State::Ready) << v.error;
        EXPECT_TRUE(v.fromDisk) << i;
        EXPECT_DOUBLE_EQ(v.data->meta.maxDensity, maxRho[i]);
    }
    const auto s = c.stats();
    EXPECT_EQ(s.loads, 6u);
    EXPECT_EQ(s.bakes, 0u);
    EXPECT_TRUE(f.disk.index(f.ds.source(), src.baker().params()).allStepsMax().has_value());
}

TEST(StepStream, ADamagedDiskEntryIsRebakedDuringPlayback) {
    Fixture f;
    {
        cache::StepBaker baker(f.ds, f.plan, f.options, &f.disk);
        for (std::size_t i = 0; i < 6; ++i) baker.get(i);
    }
    cache::StepBaker probe(f.ds, f.plan, f.options, &f.disk);
    const fs::path entry =
        f.disk.entryPath(f.ds.source(), probe.params(), 2, cache::Product::Density);
    {
        std::vector<char> bytes = test::fileBytes(entry.string());
        ASSERT_GT(bytes.size(), 400u);
        bytes[bytes.size() - 200] = char(bytes[bytes.size() - 200] ^ 0x5a);
        std::ofstream out(entry, std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), std::streamsize(bytes.size()));
    }
    cache::StepBakerSource src(f.ds, f.plan, f.options, &f.disk);
    StepCache c(src, {});
    std::vector<std::string> warnings;
    for (std::size_t i = 0; i < 6; ++i) {
        const StepView v = play(c, i);
        ASSERT_EQ(v.state, StepView::State::Ready) << v.error;
        EXPECT_EQ(v.fromDisk, i != 2) << i;
        for (std::string& w : c.takeWarnings()) warnings.push_back(std::move(w));
    }
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find(entry.filename().string()), std::string::npos) << warnings[0];
    EXPECT_NE(warnings[0].find("rebaking"), std::string::npos) << warnings[0];
    EXPECT_TRUE(f.disk.load(f.ds.source(), probe.params(), 2, false).has_value());  // replaced
}

TEST(StepStream, AMalformedStepIsAnErrorForThatStepAndPlaybackGoesOn) {
    test::TempDir dir;
    const std::string path = dir.file("bad.h5part");
    {
        test::H5Builder b(path);
        b.attribute("/", "SeedVolume", 1.0);
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int s = 0; s < 5; ++s) {
            std::vector<double> xyz(3 * 500);
            for (double& v : xyz) v = u(rng);
            if (s == 2) {  // x, y and z of different lengths
                b.group("/Step#2");
                b.floats("/Step#2/x", {0.1f, 0.2f, 0.3f})
                    .floats("/Step#2/y", {0.1f, 0.2f})
                    .floats("/Step#2/z", {0.5f});
            } else {
                test::addH5PartStep(b, "/Step#" + std::to_string(s), xyz, 0.1 * s);
            }
        }
    }
    const ingest::Dataset ds = ingest::Dataset::open(path);
    ASSERT_EQ(ds.stepCount(), 5u);
    const ingest::BakePlan plan = ingest::planBake(ds, {.k = 4.0});
    cache::DiskCache disk(dir.path() / "cache");
    cache::StepBakerSource src(ds, plan, {{}, kernels::Backend::Tbb}, &disk);
    StepCache c(src, {});
    for (std::size_t i = 0; i < 5; ++i) {
        const StepView v = play(c, i);
        if (i == 2) {
            ASSERT_EQ(v.state, StepView::State::Failed);
            EXPECT_NE(v.error.find("/Step#2"), std::string::npos) << v.error;
            EXPECT_NE(v.error.find("mismatched lengths"), std::string::npos) << v.error;
        } else {
            EXPECT_EQ(v.state, StepView::State::Ready) << i << ": " << v.error;
        }
    }
    EXPECT_EQ(c.stats().failures, 1u);
}

TEST(StepStream, PeakRssStaysWithinTheBudgetPlusAFixedOverhead) {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP()
        << "AddressSanitizer holds freed memory in quarantine: RSS measures it, not the cache";
#endif
    // 100 steps of 4 MiB (400 MiB in all, pages written) through a 24 MiB budget.
    constexpr std::size_t kStep = std::size_t(4) << 20, kBudget = std::size_t(24) << 20;
    constexpr std::size_t kOverhead = std::size_t(64) << 20;  // generous: threads, in-flight steps
    plume::resetPeakResident();
    const std::size_t base = std::max(plume::residentBytes(), std::size_t(1));
    const std::size_t hwm0 = plume::peakResidentBytes();
    if (hwm0 == 0) GTEST_SKIP() << "no /proc/self/status";
    test::SyntheticSource src(100, kStep);
    cache::StepCacheOptions o;
    o.memoryBudget = kBudget;
    o.ioThreads = 2;
    o.computeThreads = 2;
    {
        StepCache c(src, o);
        for (std::size_t i = 0; i < 100; ++i) ASSERT_EQ(play(c, i).state, StepView::State::Ready);
        EXPECT_LE(c.stats().peakResidentBytes, kBudget);
        EXPECT_GT(c.stats().evictions, 80u);
    }
    const std::size_t hwm = plume::peakResidentBytes();
    const bool resetWorked = hwm0 < base + kOverhead;  // else an earlier test's peak hides ours
    if (resetWorked) {
        EXPECT_LE(hwm, base + kBudget + kOverhead)
            << "peak RSS " << hwm / 1048576 << " MiB, start " << base / 1048576 << " MiB";
    }
    std::printf(
        "peak RSS %.1f MiB over a start of %.1f MiB (budget %.0f MiB, %zu steps of %.0f MiB)\n",
        double(hwm - std::min(hwm, base)) / 1048576.0, double(base) / 1048576.0,
        double(kBudget) / 1048576.0, std::size_t(100), double(kStep) / 1048576.0);
}
