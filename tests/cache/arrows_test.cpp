// SPDX-License-Identifier: MIT
// Trajectory arrows as a product: pathlines matched by id (shuffled ids, missing particles,
// repeated ids refused), the frame, the disk entry (written once, loaded after, a damaged one
// rebuilt), and nothing arrow-related computed unless asked for.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>

#include "plume/Error.h"
#include "plume/cache/Arrows.h"
#include "plume/cache/StepBakerSource.h"
#include "plume/ingest/H5PartWriter.h"

using namespace plume;
using namespace plume::cache;
namespace fs = std::filesystem;

namespace {

struct Temp {
    fs::path path;
    Temp() {
        path = fs::temp_directory_path() / ("plume-arrows-" + std::to_string(::getpid()) + "-" +
                                            std::to_string(std::random_device{}()));
        fs::create_directories(path);
    }
    ~Temp() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

/// Particle `id` at step `s`: two groups, ids < 100 move +x, the rest +y (0.1 per step).
std::array<double, 3> where(std::int64_t id, std::size_t s) {
    const double base[3] = {double(id % 10) * 0.01, double(id / 10 % 10) * 0.01,
                            id < 100 ? 0.0 : 1.0};
    return {base[0] + (id < 100 ? 0.1 * double(s) : 0.0),
            base[1] + (id < 100 ? 0.0 : 0.1 * double(s)), base[2]};
}

ingest::ParticleStep makeStep(std::size_t s, std::vector<std::int64_t> ids, glm::dvec3 origin) {
    ingest::ParticleStep p;
    p.index = s;
    p.origin = origin;
    p.ids = ids;
    for (std::int64_t id : ids) {
        const auto q = where(id, s);
        for (int a = 0; a < 3; ++a) p.offsets.push_back(float(q[std::size_t(a)] - origin[a]));
    }
    return p;
}

/// An H5Part file of `steps` steps of 200 particles, ids shuffled every step.
fs::path writeFile(const fs::path& dir, std::size_t steps) {
    const fs::path path = dir / "groups.h5part";
    ingest::H5PartWriter w(path);
    std::mt19937 rng(5);
    for (std::size_t s = 0; s < steps; ++s) {
        std::vector<std::int64_t> ids(200);
        std::iota(ids.begin(), ids.end(), 0);
        std::shuffle(ids.begin(), ids.end(), rng);
        std::vector<float> xyz;
        for (std::int64_t id : ids)
            for (double v : where(id, s)) xyz.push_back(float(v));
        w.writeStep(s, double(s), xyz, ids);
    }
    w.commit();
    return path;
}

/// The 4-step file in a temporary folder, opened, planned (r = 0.05), with a disk cache there.
struct Sequence {
    Temp tmp;
    ingest::Dataset ds = ingest::Dataset::open(writeFile(tmp.path, 4));
    ingest::BakePlan plan = ingest::planBake(ds, {.radius = 0.05});
    DiskCache disk{tmp.path / "cache"};
};

}  // namespace

TEST(ArrowPathlines, MatchedByIdWithShuffledIdsAndMissingParticles) {
    // Ids 0..9; step 1 lacks id 4; steps are shuffled differently; the origins differ per
    // step and from the frame.
    const auto s0 = makeStep(0, {3, 1, 4, 0, 9, 2, 8, 5, 6, 7}, {10, 0, 0});
    const auto s1 = makeStep(1, {9, 8, 7, 6, 5, 3, 2, 1, 0}, {0, 5, 0});
    const auto s2 = makeStep(2, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, {0, 0, -2});
    std::size_t missing = 0;
    const std::array<double, 3> frame{1, 1, 1};
    const kernels::Pathlines p = matchPathlines({&s0, &s1, &s2}, frame, &missing);
    EXPECT_EQ(missing, 1u);  // id 4 (absent in step 1)
    ASSERT_EQ(p.window, 3u);
    ASSERT_EQ(p.count(), 9u);
    const std::vector<std::int64_t> expected{0, 1, 2, 3, 5,
                                             6, 7, 8, 9};  // the current step's order
    for (std::size_t i = 0; i < expected.size(); ++i)
        for (std::size_t s = 0; s < 3; ++s) {
            const auto q = where(expected[i], s);
            for (std::size_t a = 0; a < 3; ++a)
                EXPECT_NEAR(p.xyz[3 * (i * 3 + s) + a], q[a] - frame[a], 1e-5)
                    << "pathline " << i << " step " << s;
        }
}

TEST(ArrowPathlines, RepeatedIdsAreRefusedNamingTheStep) {
    // Step 1 holds id 7 twice: matching by id would pair the wrong particles.
    const auto s0 = makeStep(0, {3, 1, 4, 0, 9, 2, 8, 5, 6, 7}, {0, 0, 0});
    const auto s1 = makeStep(1, {9, 8, 7, 6, 5, 3, 2, 1, 0, 7}, {0, 0, 0});
    try {
        (void)matchPathlines({&s0, &s1}, {0, 0, 0});
        FAIL() << "repeated ids were matched";
    } catch (const plume::Error& e) {
        EXPECT_STREQ(e.what(),
                     "step 1: 1 of 10 particles repeat an id of that step, so ids do not "
                     "identify particles: no trajectories (arrows) for this file");
    }
}

TEST(ArrowPathlines, HugeOffsetsStayExactInTheFrame) {
    // At 1e8 a float position is rounded to 8; origin + offset in double, then the frame.
    ingest::ParticleStep s0, s1;
    s0.origin = {1e8, 1e8, 0}, s0.ids = {0, 1}, s0.offsets = {0, 0, 0, 0.001f, 0, 0};
    s1.index = 1, s1.origin = {1e8 + 0.5, 1e8, 0}, s1.ids = {1, 0},
    s1.offsets = {-0.499f, 0, 0, -0.4f, 0, 0};
    const kernels::Pathlines p = matchPathlines({&s0, &s1}, {1e8, 1e8, 0});
    ASSERT_EQ(p.count(), 2u);
    EXPECT_NEAR(p.xyz[0], 0.001, 1e-7);  // id 1 stays
    EXPECT_NEAR(p.xyz[3], 0.001, 1e-7);
    EXPECT_NEAR(p.xyz[6], 0.0, 1e-7);  // id 0 moves +0.1
    EXPECT_NEAR(p.xyz[9], 0.1, 1e-7);
}

TEST(ArrowProduct, ClustersTheTwoGroupsAndKeepsOneArrowEach) {
    std::vector<ingest::ParticleStep> steps;
    std::vector<std::int64_t> ids(200);
    std::iota(ids.begin(), ids.end(), 0);
    for (std::size_t s = 0; s < 3; ++s) steps.push_back(makeStep(s, ids, {0, 0, 0}));
    const kernels::Pathlines p = matchPathlines({&steps[0], &steps[1], &steps[2]}, {0, 0, 0});
    ArrowParams params{3, 0.15, 3 * 0.2 * 0.2, 50};
    TrajectoryArrows t = arrowsFromPathlines(p, params);
    EXPECT_EQ(t.pathlines, 200u);
    EXPECT_EQ(t.count(), 2u);
    EXPECT_EQ(t.clusters, 2u);
    EXPECT_EQ(t.members, (std::vector<std::uint32_t>{100, 100}));
    // The +x group's arrow runs along x, the other along y.
    EXPECT_NEAR(t.xyz[6] - t.xyz[0], 0.2, 1e-6);
    EXPECT_NEAR(t.xyz[9 + 7] - t.xyz[9 + 1], 0.2, 1e-6);
    params.minLength = 0.25;  // longer than every pathline (0.2)
    t = arrowsFromPathlines(p, params);
    EXPECT_EQ(t.count(), 0u);
    EXPECT_EQ(t.tooShort, 200u);
    // One step: no history, no arrows.
    EXPECT_EQ(arrowsFromPathlines(matchPathlines({&steps[0]}, {0, 0, 0}), params).count(), 0u);
}

TEST(ArrowProduct, StoredOnceLoadedAfterAndRebuiltWhenDamaged) {
    Sequence seq;
    const ingest::Dataset& ds = seq.ds;
    const ingest::BakePlan& plan = seq.plan;
    DiskCache& disk = seq.disk;
    const ArrowParams params{3, 0.1, 3 * 0.2 * 0.2, 10};
    TrajectoryArrows first;
    {
        ArrowBaker b(ds, plan, params, &disk);
        first = b.get(3);
        EXPECT_EQ(b.computed(), 1u);
        EXPECT_EQ(first.count(), 2u);
        EXPECT_EQ(first.window, 3u);
        EXPECT_EQ(first.pathlines, 200u);
        EXPECT_TRUE(fs::is_regular_file(b.entryPath(3)));
        EXPECT_EQ(b.entryPath(3).parent_path(),
                  disk.folder(ds.source(), {plan.radius, plan.voxelSize, plan.frameOrigin}));
        // Step 1: a window of two steps only.
        EXPECT_EQ(b.get(1).window, 2u);
        EXPECT_EQ(b.get(0).count(), 0u);
    }
    ArrowBaker again(ds, plan, params, &disk);
    const TrajectoryArrows loaded = again.get(3);
    EXPECT_EQ(again.computed(), 0u);
    EXPECT_EQ(again.loaded(), 1u);
    EXPECT_EQ(loaded.xyz, first.xyz);
    EXPECT_EQ(loaded.members, first.members);
    EXPECT_EQ(loaded.clusters, first.clusters);
    // Other thresholds: another entry.
    ArrowBaker other(ds, plan, {3, 0.1, 3 * 0.01 * 0.01, 1}, &disk);
    EXPECT_NE(other.entryPath(3), again.entryPath(3));
    EXPECT_FALSE(other.load(3).has_value());
    // A flipped byte: reported, recomputed, replaced.
    {
        std::fstream f(again.entryPath(3), std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(100);
        f.put('\x5a');
    }
    std::vector<std::string> warnings;
    ArrowBaker damaged(ds, plan, params, &disk);
    EXPECT_EQ(damaged.get(3, &warnings).xyz, first.xyz);
    EXPECT_EQ(damaged.computed(), 1u);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("checksum"), std::string::npos) << warnings[0];
    EXPECT_THROW(ArrowBaker(ds, plan, {1, 0, 1, 1}, &disk), plume::Error);
    EXPECT_THROW(damaged.get(4), plume::Error);
}

TEST(ArrowProduct, NothingArrowRelatedUnlessAsked) {
    Sequence seq;
    const ingest::Dataset& ds = seq.ds;
    const ingest::BakePlan& plan = seq.plan;
    DiskCache& disk = seq.disk;
    auto arrowFiles = [&] {
        std::size_t n = 0;
        std::error_code ec;
        for (const auto& e : fs::recursive_directory_iterator(disk.root(), ec))
            n += e.path().filename().string().find(".arrows-") != std::string::npos;
        return n;
    };
    auto run = [&](std::optional<ArrowParams> arrows) {
        StepBakerOptions o;
        o.products.arrows = arrows;
        StepBakerSource source(ds, plan, o, &disk);
        std::vector<std::string> w;
        auto f = source.fetch(3, {});
        BakedStep s = f.step ? std::move(*f.step) : source.bake(3, *f.input, w, {});
        return std::make_pair(std::move(s), source.arrowComputations());
    };
    auto [plain, computations] = run(std::nullopt);
    EXPECT_FALSE(plain.arrows.has_value());
    EXPECT_EQ(computations, 0u);
    EXPECT_EQ(arrowFiles(), 0u);
    const std::size_t plainBytes = plain.bytes();
    // Asked for: computed with the step (the density is on disk by now), then loaded from disk.
    for (int pass = 0; pass < 2; ++pass) {
        auto [withArrows, n] = run(ArrowParams{3, 0.1, 3 * 0.2 * 0.2, 10});
        ASSERT_TRUE(withArrows.arrows.has_value()) << "pass " << pass;
        EXPECT_EQ(withArrows.arrows->count(), 2u);
        EXPECT_EQ(n, pass == 0 ? 1u : 0u);  // the second pass loads the entry
        EXPECT_GT(withArrows.bytes(), plainBytes);
        EXPECT_EQ(arrowFiles(), 1u);
    }
}
