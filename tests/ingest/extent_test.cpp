// SPDX-License-Identifier: MIT
// The robust extent (Extent.h): the box holding most particles, the outliers beyond it, and
// that it leaves ordinary clouds exactly at their bounds.
#include <gtest/gtest.h>

#include <chrono>
#include <random>

#include "plume/ingest/Extent.h"
#include "plume/ingest/ParticleStep.h"

using namespace plume::ingest;

namespace {

// A step from double positions: origin 0, ids 1000 + row, bounds in double.
ParticleStep stepOf(const std::vector<double>& xyz) {
    ParticleStep s;
    s.idsFromFile = true;
    for (std::size_t i = 0; i < xyz.size(); ++i) s.offsets.push_back(float(xyz[i]));
    for (std::size_t i = 0; i < xyz.size() / 3; ++i) {
        s.ids.push_back(std::int64_t(1000 + i));
        s.bounds.extend(glm::dvec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]));
    }
    return s;
}

std::vector<double> uniformCube(std::size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> xyz(3 * n);
    for (double& v : xyz) v = double(float(u(rng)));
    return xyz;
}

}  // namespace

TEST(Extent, OneRunawayParticleIsAnOutlierNotTheExtent) {
    auto xyz = uniformCube(199, 1);
    xyz.insert(xyz.end(), {1e6, 0.5, 0.5});
    const Extent e = robustExtent(stepOf(xyz));
    EXPECT_EQ(e.count, 200u);
    EXPECT_EQ(e.outliers, 1u);
    ASSERT_EQ(e.outlierIds.size(), 1u);
    EXPECT_EQ(e.outlierIds[0], 1199);
    EXPECT_DOUBLE_EQ(e.full.hi.x, 1e6);
    EXPECT_LE(e.box.hi.x, 1.0);
    EXPECT_GE(e.box.lo.x, 0.0);
    EXPECT_GT(e.box.size().x, 0.95);
    EXPECT_GT(e.box.size().y, 0.95);
    EXPECT_NEAR(e.reach(), 1e6, 1.0);
    const std::string w = e.warning("the radius rule");
    EXPECT_NE(w.find("1 particle of 200 (id 1199) lies outside"), std::string::npos) << w;
    EXPECT_NE(w.find("1e+06"), std::string::npos) << w;
    EXPECT_NE(w.find("the radius rule use that box"), std::string::npos) << w;
}

TEST(Extent, OrdinaryCloudsKeepTheirExactBounds) {
    for (unsigned seed : {2u, 3u}) {
        const auto xyz = uniformCube(5000, seed);
        const ParticleStep s = stepOf(xyz);
        const Extent e = robustExtent(s);
        EXPECT_EQ(e.outliers, 0u);
        EXPECT_EQ(e.box.lo, s.bounds.lo);
        EXPECT_EQ(e.box.hi, s.bounds.hi);
        EXPECT_EQ(e.warning("x"), "");
    }
    // A Gaussian's tails are not outliers: its fence lies at +-7.7 sigma.
    std::mt19937 rng(4);
    std::normal_distribution<double> g(5.0, 2.0);
    std::vector<double> xyz(3 * 200000);
    for (double& v : xyz) v = double(float(g(rng)));
    EXPECT_EQ(robustExtent(stepOf(xyz)).outliers, 0u);
}

TEST(Extent, FlatCoincidentAndSmallStepsHaveNoFenceAlongTheirFlatAxes) {
    // All at one point: the box is that point, nothing is an outlier.
    std::vector<double> point;
    for (int i = 0; i < 1000; ++i) point.insert(point.end(), {0.25, -3.0, 7.0});
    Extent e = robustExtent(stepOf(point));
    EXPECT_EQ(e.outliers, 0u);
    EXPECT_EQ(e.box.size(), glm::dvec3(0.0));
    // 995 coincident and 5 spread: no width along any axis core, so no outliers either.
    for (int i = 0; i < 5; ++i) point[3 * std::size_t(i)] = 100.0 * i;
    EXPECT_EQ(robustExtent(stepOf(point)).outliers, 0u);
    // A flat cloud with a runaway in the plane: the fence works along x and y.
    auto flat = uniformCube(999, 5);
    for (std::size_t i = 0; i < flat.size(); i += 3) flat[i + 2] = 0.0;
    flat.insert(flat.end(), {0.5, -1e4, 0.0});
    e = robustExtent(stepOf(flat));
    EXPECT_EQ(e.outliers, 1u);
    EXPECT_EQ(e.box.size().z, 0.0);
    EXPECT_GT(e.box.lo.y, -0.01);
    // Under 200 particles nobody is called an outlier.
    auto few = uniformCube(100, 6);
    few.insert(few.end(), {1e6, 0, 0});
    EXPECT_EQ(robustExtent(stepOf(few)).outliers, 0u);
    EXPECT_TRUE(robustExtent(ParticleStep{}).box.empty());
}

TEST(Extent, HugeOffsetsWithATinyExtent) {
    // Offsets from an origin at 1e8: the box is found in offsets and placed back in double.
    ParticleStep s;
    s.origin = glm::dvec3(1e8, -1e8, 3.0);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-5e-4f, 5e-4f);
    for (int i = 0; i < 3000; ++i)
        for (int a = 0; a < 3; ++a) s.offsets.push_back(u(rng));
    s.offsets.insert(s.offsets.end(), {1.0f, 0.0f, 0.0f});  // a runaway 1 away: 1000x the extent
    for (std::size_t i = 0; i < s.count(); ++i) s.bounds.extend(s.position(i));
    const Extent e = robustExtent(s);
    EXPECT_EQ(e.outliers, 1u);
    EXPECT_NEAR(e.box.hi.x, 1e8 + 5e-4, 1e-6);
    EXPECT_NEAR(e.box.lo.y, -1e8 - 5e-4, 1e-6);
    EXPECT_LT(e.box.size().x, 1.001e-3);
}

TEST(Extent, IsCheapAtTenMillionParticles) {
    ParticleStep s;
    const std::size_t n = 10'000'000;
    s.offsets.resize(3 * n);
    std::uint32_t x = 12345;
    for (float& v : s.offsets) v = float((x = x * 1664525u + 1013904223u) >> 8) * 0x1p-24f;
    s.offsets[0] = 1e9f;
    s.bounds.lo = glm::dvec3(0.0), s.bounds.hi = glm::dvec3(1e9, 1.0, 1.0);
    const auto t0 = std::chrono::steady_clock::now();
    const Extent e = robustExtent(s);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(e.outliers, 1u);
    EXPECT_EQ(e.outlierIds, std::vector<std::int64_t>{0});  // no ids read: the row
    EXPECT_NE(e.warning("x").find("(row 0)"), std::string::npos) << e.warning("x");
    EXPECT_LT(seconds, 1.5) << "one pass over 1e7 positions and a sort of 65,536 samples";
    std::printf("robustExtent of 1e7 particles: %.3f s\n", seconds);
}
