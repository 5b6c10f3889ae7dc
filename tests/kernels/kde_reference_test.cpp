// SPDX-License-Identifier: MIT
// The float64 reference of eq. 1 and 2 against independent golden values and analytic cases.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "plume/kernels/Kde.h"

using namespace plume::kernels;

namespace {

nlohmann::json golden() {
    std::ifstream in(std::string(PLUME_TEST_DATA) + "/golden/kde_eq1_eq2_eq3.json");
    if (!in) ADD_FAILURE() << "missing golden file";
    return nlohmann::json::parse(in);
}

std::vector<double> flatten(const nlohmann::json& rows, double shift = 0) {
    std::vector<double> out;
    for (const auto& row : rows)
        for (const auto& v : row) out.push_back(v.get<double>() + shift);
    return out;
}

}  // namespace

TEST(KdeReference, MatchesTheGoldenValuesAsGivenAndShiftedBy1e6) {
    const auto g = golden();
    const double r = g["radius"];
    for (double shift : {0.0, 1e6}) {
        const std::vector<double> particles = flatten(g["particles"], shift);
        const std::vector<double> probes = flatten(g["probes"], shift);
        const std::size_t m = probes.size() / 3;
        std::vector<double> rho(m), grad(3 * m);
        densityAtPoints(particles, r, probes, rho, grad);
        double maxRho = 0, maxGrad = 0;
        for (std::size_t p = 0; p < m; ++p) {
            maxRho = std::max(maxRho, g["density"][p].get<double>());
            for (int c = 0; c < 3; ++c)
                maxGrad = std::max(maxGrad, std::abs(g["gradient"][p][c].get<double>()));
        }
        for (std::size_t p = 0; p < m; ++p) {
            EXPECT_NEAR(rho[p], g["density"][p].get<double>(), 1e-9 * maxRho)
                << "probe " << p << " shift " << shift;
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(grad[3 * p + std::size_t(c)], g["gradient"][p][c].get<double>(),
                            1e-8 * maxGrad)
                    << "probe " << p << " shift " << shift;
        }
    }
}

TEST(KdeReference, RadiusRuleMatchesTheGoldenValue) {
    const auto rule = golden()["radius_rule"];
    EXPECT_NEAR(kernelRadius(rule["V_bounding_box"], rule["N"], rule["k"]), rule["r"].get<double>(),
                1e-12);
    EXPECT_EQ(kernelRadius(0.0, 10), 0.0);
    EXPECT_EQ(kernelRadius(1.0, 0), 0.0);
}

TEST(KdeReference, OneParticleReproducesTheKernelAndItsIntegral) {
    const double r = 1.0, h = r / 8;
    const std::vector<double> one = {0.013, -0.02, 0.031};
    const KdeBlocks b = bakeReference(one, {r, h, true});
    double sum = 0;
    for (float v : b.density) sum += v;
    EXPECT_NEAR(sum * h * h * h, kernelIntegral(r), 2e-3 * kernelIntegral(r));
    // The voxel nearest the particle holds the kernel profile there.
    const double d2 =
        (0 - one[0]) * (0 - one[0]) + (0 - one[1]) * (0 - one[1]) + (0 - one[2]) * (0 - one[2]);
    EXPECT_NEAR(b.densityAt(0, 0, 0), std::pow(1 - d2 / (r * r), 3), 1e-6);
    EXPECT_FLOAT_EQ(static_cast<float>(b.maxDensity), b.densityAt(0, 0, 0));
    const std::size_t inside = [&] {
        std::size_t n = 0;
        for (int x = -8; x <= 8; ++x)
            for (int y = -8; y <= 8; ++y)
                for (int z = -8; z <= 8; ++z) {
                    const double dx = x * h - one[0], dy = y * h - one[1], dz = z * h - one[2];
                    n += dx * dx + dy * dy + dz * dz < r * r;
                }
        return n;
    }();
    EXPECT_EQ(b.activeVoxels, inside);
}

TEST(KdeReference, GradientMatchesCentralDifferences) {
    const std::vector<double> particles = {0, 0, 0, 0.3, 0.1, -0.2, -0.25, 0.2, 0.1};
    const double r = 0.7, e = 1e-6;
    const std::vector<double> at = {0.1, 0.05, -0.03};
    std::vector<double> rho(1), grad(3);
    densityAtPoints(particles, r, at, rho, grad);
    for (int c = 0; c < 3; ++c) {
        std::vector<double> plus = at, minus = at;
        plus[std::size_t(c)] += e, minus[std::size_t(c)] -= e;
        std::vector<double> rp(1), rm(1);
        densityAtPoints(particles, r, plus, rp);
        densityAtPoints(particles, r, minus, rm);
        EXPECT_NEAR(grad[std::size_t(c)], (rp[0] - rm[0]) / (2 * e), 1e-6);
    }
}

TEST(KdeReference, UniformLatticeGivesAFlatInterior) {
    // Spacing a, radius r = 3a: the interior density is the lattice sum of the kernel.
    const double a = 0.1, r = 0.3;
    std::vector<double> lattice;
    for (int x = -10; x <= 10; ++x)
        for (int y = -10; y <= 10; ++y)
            for (int z = -10; z <= 10; ++z) lattice.insert(lattice.end(), {x * a, y * a, z * a});
    double expected = 0;
    for (int x = -3; x <= 3; ++x)
        for (int y = -3; y <= 3; ++y)
            for (int z = -3; z <= 3; ++z) {
                const double d2 = (x * x + y * y + z * z) * a * a;
                if (d2 < r * r) expected += std::pow(1 - d2 / (r * r), 3);
            }
    const std::vector<double> probes = {0, 0, 0, 0.05, 0.05, 0.05, 0.2, -0.1, 0.3};
    std::vector<double> rho(3), grad(9);
    densityAtPoints(lattice, r, probes, rho, grad);
    EXPECT_NEAR(rho[0], expected, 1e-9);
    // Off-lattice points see nearly the same density (the kernel is smooth at r = 3a).
    EXPECT_NEAR(rho[1], expected, 0.02 * expected);
    EXPECT_NEAR(rho[2], expected, 1e-9);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(grad[std::size_t(c)], 0.0, 1e-9);
}

TEST(KdeReference, HardCasesStayFinite) {
    const double r = 0.5;
    // Two particles exactly r apart: each sees only itself at its centre.
    {
        const std::vector<double> two = {0, 0, 0, r, 0, 0}, at = {0, 0, 0, r / 2, 0, 0};
        std::vector<double> rho(2), grad(6);
        densityAtPoints(two, r, at, rho, grad);
        EXPECT_DOUBLE_EQ(rho[0], 1.0);
        EXPECT_NEAR(rho[1], 2 * std::pow(0.75, 3), 1e-12);
        EXPECT_NEAR(grad[3], 0.0, 1e-12);  // symmetric midpoint
    }
    // A million coincident particles: density N at the centre, gradient exactly zero.
    {
        const std::vector<double> many(3 * 1000000, 0.25);
        const std::vector<double> at = {0.25, 0.25, 0.25, 0.5, 0.25, 0.25};
        std::vector<double> rho(2), grad(6);
        densityAtPoints(many, r, at, rho, grad);
        EXPECT_DOUBLE_EQ(rho[0], 1e6);
        EXPECT_EQ(grad[0], 0.0);
        EXPECT_NEAR(rho[1], 1e6 * std::pow(0.75, 3), 1e-3);
        for (double v : grad) EXPECT_TRUE(std::isfinite(v));
    }
    // Nothing: empty grid, max 0.
    {
        const KdeBlocks empty = bakeReference({}, {r, 0.1, true});
        EXPECT_EQ(empty.blockCount(), 0u);
        EXPECT_EQ(empty.maxDensity, 0.0);
        EXPECT_EQ(empty.activeVoxels, 0u);
    }
}
