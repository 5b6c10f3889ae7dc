// SPDX-License-Identifier: MIT
// Ambient occlusion from the density (Occlusion.h) on analytic configurations: a homogeneous
// medium against 1 - exp(-n pi a^2 D), an isolated particle unoccluded, the centre of a dense
// ball strongly occluded and its surface about half, empty steps, one particle, coincident
// particles, a radius below one voxel; the samplers agree with the grid.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "plume/Error.h"
#include "plume/kernels/Kde.h"
#include "plume/kernels/Occlusion.h"

using namespace plume::kernels;

namespace {

struct Baked {
    KdeBlocks density;
    GridFrame frame;
    OcclusionGrid ao;
};

/// Bakes `xyz` (world = frame coordinates, origin 0) at radius r, voxel r/4, then the AO.
Baked bake(const std::vector<float>& xyz, double r, double sphereRadius, double distance,
           int samples = 32, double voxel = 0) {
    Baked b;
    const double h = voxel > 0 ? voxel : r / 4;
    b.density = bakeBinned(xyz, {r, h, false});
    b.frame = {{0, 0, 0}, h};
    OcclusionSettings s;
    s.samples = samples;
    s.distance = distance;
    s.extinction = sphereExtinction(r, sphereRadius);
    b.ao = bakeOcclusion(b.density, b.frame, s);
    return b;
}

std::vector<float> lattice(int n, float side) {
    std::vector<float> xyz;
    const float step = side / float(n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                xyz.push_back((float(i) + 0.5f) * step - side / 2);
                xyz.push_back((float(j) + 0.5f) * step - side / 2);
                xyz.push_back((float(k) + 0.5f) * step - side / 2);
            }
    return xyz;
}

}  // namespace

TEST(Occlusion, HomogeneousMediumMatchesBeerLambert) {
    // 37^3 particles in a unit cube: n = 50653; inside (farther than D + r from the faces)
    // A = 1 - exp(-n pi a^2 D) exactly, the same in every direction.
    const int m = 37;
    const auto xyz = lattice(m, 1.f);
    const double n = double(m) * m * m, r = 0.16, D = 0.2;
    const double a = std::sqrt(1.0 / (std::numbers::pi * n * D));  // tau = 1
    const Baked b = bake(xyz, r, a, D);
    const double expected = 1 - std::exp(-1.0);
    EXPECT_NEAR(occlusionAt(b.ao, {0, 0, 0}), expected, 0.03);
    EXPECT_NEAR(occlusionAt(b.ao, {0.05, -0.03, 0.02}), expected, 0.03);
    // At a face's centre, half the directions leave the medium at once.
    const float face = occlusionAt(b.ao, {0.5 - 0.5 / m, 0, 0});
    EXPECT_GT(face, 0.2f);
    EXPECT_LT(face, expected - 0.1);
}

TEST(Occlusion, IsolatedParticleIsUnoccludedAndBallCentreStronglyOccluded) {
    // 20000 particles uniform in a ball of radius 1, spheres of the radius that fills space
    // (r0: N spheres of volume V / N), and one particle 20 away from everything.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    std::vector<float> xyz;
    const int N = 20000;
    while (xyz.size() < 3 * std::size_t(N)) {
        const float x = u(rng), y = u(rng), z = u(rng);
        if (x * x + y * y + z * z > 1.f) continue;
        xyz.insert(xyz.end(), {x, y, z});
    }
    xyz.insert(xyz.end(), {20.f, 0.f, 0.f});
    const double V = 4.0 / 3.0 * std::numbers::pi;
    const double r = kernelRadius(V, N), r0 = r / 12.0;
    const Baked b = bake(xyz, r, r0, 0.5);
    const float centre = occlusionAt(b.ao, {0, 0, 0});
    const float isolated = occlusionAt(b.ao, {20, 0, 0});
    const float surface = occlusionAt(b.ao, {1, 0, 0});
    EXPECT_GT(centre, 0.9f);
    EXPECT_GE(isolated, 0.f);
    EXPECT_LT(isolated, 0.03f);
    // On the surface at least the inward half of the directions is blocked; less than inside.
    EXPECT_GT(surface, 0.45f);
    EXPECT_LT(surface, centre - 0.05f);
    // The per-particle sampler agrees with the point sampler (to the byte).
    std::vector<std::uint8_t> perParticle(xyz.size() / 3);
    occlusionAtPoints(b.ao, {0, 0, 0}, xyz, perParticle);
    EXPECT_NEAR(perParticle.back() / 255.0, isolated, 1.0 / 255);
    for (std::size_t p = 0; p < perParticle.size(); p += 997) {
        const float at = occlusionAt(b.ao, {xyz[3 * p], xyz[3 * p + 1], xyz[3 * p + 2]});
        EXPECT_NEAR(perParticle[p] / 255.0, at, 1.0 / 255 + 1e-6) << p;
    }
    // At most 1/8 of the density's voxels (coarsen 2), within the 25 % bound.
    EXPECT_LE(b.ao.values.size() * 8, b.density.density.size() + 8 * 512 * 8);
}

TEST(Occlusion, EmptyStepGivesEmptyGrid) {
    const Baked b = bake({}, 0.1, 0.01, 0.2);
    EXPECT_TRUE(b.ao.empty());
    EXPECT_EQ(b.ao.computedVoxels, 0u);
    EXPECT_EQ(occlusionAt(b.ao, {0, 0, 0}), 0.f);
    std::vector<std::uint8_t> none;
    occlusionAtPoints(b.ao, {0, 0, 0}, {}, none);
}

TEST(Occlusion, OneParticleAndCoincidentParticlesAreFinite) {
    const Baked one = bake({0.f, 0.f, 0.f}, 0.1, 0.1 / 12, 0.2);
    ASSERT_FALSE(one.ao.empty());
    const float a = occlusionAt(one.ao, {0, 0, 0});
    EXPECT_TRUE(std::isfinite(a));
    EXPECT_LT(a, 0.03f);  // its own kernel: 2.25 (a / r)^2 of optical depth at most
    // 10^4 particles at one point: the same answer as one particle with 10^4 times the
    // cross-section area (tau = 10^4 x 2.25 / 144 >> 1 towards every direction).
    std::vector<float> same;
    for (int i = 0; i < 10000; ++i) same.insert(same.end(), {0.25f, 0.25f, 0.25f});
    const Baked many = bake(same, 0.1, 0.1 / 12, 0.2);
    const float m = occlusionAt(many.ao, {0.25, 0.25, 0.25});
    EXPECT_TRUE(std::isfinite(m));
    EXPECT_GT(m, 0.9f);
    EXPECT_LE(m, 1.f);
}

TEST(Occlusion, RadiusBelowOneVoxel) {
    // r = h / 2: most particles touch a single voxel or none. Finite, in [0, 1], 0 far away.
    const auto xyz = lattice(10, 1.f);
    const Baked b = bake(xyz, 0.05, 0.05, 0.3, 8, /*voxel*/ 0.1);
    for (const std::uint8_t v : b.ao.values) EXPECT_LE(v, 255);
    for (double x = -0.5; x <= 0.5; x += 0.07) {
        const float a = occlusionAt(b.ao, {x, 0.01, -0.02});
        EXPECT_TRUE(std::isfinite(a));
        EXPECT_GE(a, 0.f);
        EXPECT_LE(a, 1.f);
    }
    EXPECT_EQ(occlusionAt(b.ao, {5, 5, 5}), 0.f);
    EXPECT_EQ(occlusionAt(b.ao, {std::nan(""), 0, 0}), 0.f);
}

TEST(Occlusion, MoreSamplesConvergeAndSettingsAreChecked) {
    const auto xyz = lattice(20, 1.f);
    const Baked coarse = bake(xyz, 0.2, 0.02, 0.3, 4), fine = bake(xyz, 0.2, 0.02, 0.3, 256);
    EXPECT_NEAR(occlusionAt(coarse.ao, {0.45, 0, 0}), occlusionAt(fine.ao, {0.45, 0, 0}), 0.15);
    OcclusionSettings bad;
    bad.distance = 0;
    EXPECT_THROW(bakeOcclusion(coarse.density, coarse.frame, bad), std::exception);
    bad.distance = 1;
    bad.samples = 0;
    EXPECT_THROW(bakeOcclusion(coarse.density, coarse.frame, bad), std::exception);
    EXPECT_EQ(occlusionDirections(64).size(), 192u);
}

// Blocks spread over a box too large for the dense block table (> 2^22 blocks) go through the
// hash table keyed by the bake's leaf keys (ClShared.h): a second ball 100 away in every axis,
// far beyond the occlusion distance, must leave the first ball's occlusion exactly as it was.
TEST(Occlusion, FarApartClustersUseTheKeyedTableAndDoNotInteract) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    std::vector<float> ball;
    while (ball.size() < 3 * 3000) {
        const float x = u(rng), y = u(rng), z = u(rng);
        if (x * x + y * y + z * z <= 0.25f) ball.insert(ball.end(), {x, y, z});
    }
    std::vector<float> two = ball;
    for (std::size_t i = 0; i < ball.size(); ++i) two.push_back(ball[i] + 100.f);
    const double r = 0.1, a = r / 4;
    const Baked one = bake(ball, r, a, 0.3), both = bake(two, r, a, 0.3);
    ASSERT_GT(both.ao.origins.size(), one.ao.origins.size());
    // The (coarse) blocks' bounding box: 100 / (8 voxels x 2 x r/4) = 250 blocks per axis.
    EXPECT_GT(std::pow(100.0 / (16 * r / 4), 3), double(1 << 22));
    for (const std::array<double, 3> p :
         {std::array<double, 3>{0, 0, 0}, {0.3, 0, 0}, {0, -0.45, 0.1}, {0.2, 0.2, 0.2}}) {
        EXPECT_EQ(occlusionAt(both.ao, p), occlusionAt(one.ao, p))
            << p[0] << " " << p[1] << " " << p[2];
        const std::array<double, 3> q{p[0] + 100, p[1] + 100, p[2] + 100};
        EXPECT_NEAR(occlusionAt(both.ao, q), occlusionAt(one.ao, p), 3.0 / 255)
            << "shifted " << p[0];
    }
    EXPECT_GT(occlusionAt(one.ao, {0, 0, 0}), 0.1f);
}

// A block past +-2^20 blocks cannot be keyed: a clear error, not a silently aliased block.
TEST(Occlusion, ABlockBeyondTheKeyableRangeIsAnError) {
    KdeBlocks d;
    // Block x = 2^20, and a bounding box of (2^20 + 1) x 5 x 5 blocks: past the dense table.
    d.origins = {{0, 0, 0}, {8 << 20, 32, 32}};
    d.density.assign(2 * KdeBlocks::kVoxels, 1.f);
    d.maxDensity = 1;
    d.activeVoxels = 2 * KdeBlocks::kVoxels;
    OcclusionSettings s;
    s.distance = 1;
    s.extinction = 1;
    s.coarsen = 1;
    try {
        (void)bakeOcclusion(d, {{0, 0, 0}, 1.0}, s);
        ADD_FAILURE() << "no error";
    } catch (const plume::Error& e) {
        EXPECT_NE(std::string(e.what()).find("beyond +-2^20 blocks"), std::string::npos)
            << e.what();
    }
}
