// SPDX-License-Identifier: MIT
// Pathline clustering (trajectory arrows): similarity, the length filter, the greedy order, the
// strictly-less rule, the cluster-size filter, and the spatial hash giving exactly the brute
// force's clusters on random inputs with ties and thresholds at exact distances.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "plume/Error.h"
#include "plume/kernels/Pathlines.h"

using namespace plume::kernels;

namespace {

/// Stationary pathlines (every position the same) at the given points, `window` positions each.
Pathlines stationary(const std::vector<std::array<float, 3>>& points, std::size_t window = 3) {
    Pathlines p;
    p.window = window;
    for (const auto& q : points)
        for (std::size_t s = 0; s < window; ++s) p.xyz.insert(p.xyz.end(), q.begin(), q.end());
    return p;
}

using ClusterFn = Clusters (*)(const Pathlines&, const ClusterSettings&);
Clusters brute(const Pathlines& p, const ClusterSettings& s) {
    return clusterPathlinesBruteForce(p, s);
}
const ClusterFn kBoth[2] = {clusterPathlines, brute};

void expectSame(const Clusters& a, const Clusters& b, const std::string& what) {
    EXPECT_EQ(a.clusterOf, b.clusterOf) << what;
    EXPECT_EQ(a.reference, b.reference) << what;
    EXPECT_EQ(a.size, b.size) << what;
    EXPECT_EQ(a.kept, b.kept) << what;
    EXPECT_EQ(a.tooShort, b.tooShort) << what;
    EXPECT_EQ(a.inDropped, b.inDropped) << what;
}

}  // namespace

TEST(Pathlines, SimilarityIsTheSumOfSquaredDistancesOverTheWindow) {
    Pathlines p;
    p.window = 3;
    p.xyz = {0, 0, 0, 1, 0, 0, 2, 0, 0,   // along x
             0, 1, 0, 1, 1, 0, 2, 3, 4};  // offsets (0,1,0), (0,1,0), (0,3,4)
    EXPECT_DOUBLE_EQ(pathlineSimilarity(p, 0, 1), 1.0 + 1.0 + 25.0);
    EXPECT_DOUBLE_EQ(pathlineSimilarity(p, 1, 0), 27.0);
    EXPECT_DOUBLE_EQ(pathlineSimilarity(p, 0, 0), 0.0);
    EXPECT_DOUBLE_EQ(pathlineLength(p, 0), 2.0);
    EXPECT_DOUBLE_EQ(pathlineLength(p, 1), 1.0 + std::sqrt(1.0 + 4.0 + 16.0));
}

TEST(Pathlines, GreedyTakesReferencesInIndexOrder) {
    // Points 0, 0.75, 1.5 on x; window 2 -> similarity 2 d^2: neighbours 1.125, ends 4.5.
    const ClusterSettings s{2.0, 0.0, 1};
    for (const bool fast : {false, true}) {
        const ClusterFn run = fast ? clusterPathlines : brute;
        const Clusters abc = run(stationary({{0, 0, 0}, {0.75f, 0, 0}, {1.5f, 0, 0}}, 2), s);
        EXPECT_EQ(abc.reference, (std::vector<std::uint32_t>{0, 2}));  // 0 takes 1; 2 is left alone
        EXPECT_EQ(abc.clusterOf, (std::vector<std::int32_t>{0, 0, 1}));
        // The middle one first: it takes both ends.
        const Clusters bac = run(stationary({{0.75f, 0, 0}, {0, 0, 0}, {1.5f, 0, 0}}, 2), s);
        EXPECT_EQ(bac.reference, (std::vector<std::uint32_t>{0}));
        EXPECT_EQ(bac.size, (std::vector<std::uint32_t>{3}));
    }
}

TEST(Pathlines, ThresholdIsStrictlyLessThan) {
    // Distance 1 at each of 3 positions: similarity exactly 3.
    const Pathlines p = stationary({{0, 0, 0}, {1, 0, 0}});
    for (const ClusterFn run : kBoth) {
        EXPECT_EQ(run(p, {3.0, 0, 1}).reference.size(), 2u);
        EXPECT_EQ(run(p, {std::nextafter(3.0, 4.0), 0, 1}).reference.size(), 1u);
        EXPECT_EQ(run(p, {0.0, 0, 1}).reference.size(), 2u);  // nothing is below 0, not even itself
        EXPECT_EQ(run(p, {std::numeric_limits<double>::infinity(), 0, 1}).reference.size(), 1u);
    }
}

TEST(Pathlines, ShortPathlinesAndSmallClustersAreDropped) {
    Pathlines p;
    p.window = 3;
    // 0: length 2 (kept at minLength 2: "below" drops), 1: length 1.5 (dropped), 2, 3: near 0.
    p.xyz = {0, 0,    0, 1, 0,    0, 2, 0,    0, 0,  0, 0, 1,  0, 0, 1.5f, 0, 0,
             0, 0.1f, 0, 1, 0.1f, 0, 2, 0.1f, 0, 10, 0, 0, 11, 0, 0, 12,   0, 0};
    for (const ClusterFn run : kBoth) {
        const Clusters c = run(p, {0.5, 2.0, 2});
        EXPECT_EQ(c.tooShort, 1u);
        EXPECT_EQ(c.clusterOf, (std::vector<std::int32_t>{0, -1, 0, 1}));
        EXPECT_EQ(c.kept, (std::vector<std::uint32_t>{0}));  // cluster 1 has one member < 2
        EXPECT_EQ(c.inDropped, 1u);
    }
}

TEST(Pathlines, NonFiniteInputIsDroppedOrRefused) {
    Pathlines p = stationary({{0, 0, 0}, {0, 0, 0}});
    p.xyz[4] = std::numeric_limits<float>::quiet_NaN();
    for (const ClusterFn run : kBoth) {
        const Clusters c = run(p, {1.0, 0, 1});
        EXPECT_EQ(c.tooShort, 1u);
        EXPECT_EQ(c.reference.size(), 1u);
        EXPECT_THROW(run(p, {std::nan(""), 0, 1}), plume::Error);
    }
    Pathlines bad;
    bad.window = 3;
    bad.xyz.resize(10);
    EXPECT_THROW(clusterPathlines(bad, {1, 0, 1}), plume::Error);
    EXPECT_TRUE(clusterPathlines(Pathlines{3, {}}, {1, 0, 1}).reference.empty());  // no pathlines
}

TEST(Pathlines, OneCoincidentBunchIsOneCluster) {
    const Pathlines p = stationary(std::vector<std::array<float, 3>>(500, {1e6f, -3, 7}));
    const Clusters c = clusterPathlines(p, {1e-12, 0, 1});
    EXPECT_EQ(c.reference.size(), 1u);
    EXPECT_EQ(c.size[0], 500u);
}

// Integer lattice positions (many exact ties: similarities are small integers) and thresholds
// set to exact similarity values, and float positions with thresholds equal to the similarity
// of a random pair: the hash must give the brute force's clusters, bit for bit.
TEST(Pathlines, SpatialHashGivesTheBruteForceClusters) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 12; ++trial) {
        const std::size_t n = 2000 + std::size_t(trial) * 150, window = 2 + std::size_t(trial % 3);
        Pathlines p;
        p.window = window;
        const bool lattice = trial % 2 == 0;
        std::uniform_int_distribution<int> cell(0, 12), stepI(-1, 1);
        std::uniform_real_distribution<float> pos(-1.0f, 1.0f), move(-0.05f, 0.05f);
        for (std::size_t i = 0; i < n; ++i) {
            float q[3];
            for (float& v : q) v = lattice ? float(cell(rng)) : pos(rng);
            for (std::size_t s = 0; s < window; ++s) {
                p.xyz.insert(p.xyz.end(), q, q + 3);
                for (float& v : q) v += lattice ? float(stepI(rng)) : move(rng);
            }
        }
        std::uniform_int_distribution<std::size_t> pick(0, n - 1);
        std::vector<double> thresholds;
        if (lattice)
            thresholds = {1.0, 3.0, 8.0, 27.0};
        else
            for (int k = 0; k < 3; ++k)
                thresholds.push_back(pathlineSimilarity(p, pick(rng), pick(rng)) * 0.01);
        thresholds.push_back(pathlineSimilarity(p, 0, 1));  // exactly one pair's similarity
        for (const double t : thresholds) {
            const ClusterSettings s{t, lattice ? 1.0 : 0.02, 3};
            const Clusters brute = clusterPathlinesBruteForce(p, s), fast = clusterPathlines(p, s);
            expectSame(brute, fast,
                       "trial " + std::to_string(trial) + " threshold " + std::to_string(t));
            EXPECT_LE(fast.pairTests, brute.pairTests);
        }
    }
}
