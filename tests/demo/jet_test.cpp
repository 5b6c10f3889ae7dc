// SPDX-License-Identifier: MIT
// The jet demo: counts, determinism, the seed sphere, and the plume itself (four fast streams
// over the nozzles, merging on the axis above, with a vortex-ring head).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "plume/demo/Demo.h"

namespace plume::demo {
namespace {

constexpr double kPi = 3.14159265358979;

struct Recorded {
    SeedRegion seed;
    std::vector<double> times;
    std::vector<std::vector<float>> xyz, velocity;
};

Recorded record(std::size_t particles, std::size_t steps, std::uint64_t seed) {
    DemoOptions options;
    options.particles = particles;
    options.steps = steps;
    options.seed = seed;
    Recorded r;
    r.seed = generate("jet", options, [&](const Frame& frame) {
        r.times.push_back(frame.time);
        r.xyz.emplace_back(frame.xyz.begin(), frame.xyz.end());
        r.velocity.emplace_back(frame.velocity.begin(), frame.velocity.end());
    });
    return r;
}

constexpr std::size_t kParticles = 20000;
constexpr std::size_t kSteps = 40;

const Recorded& plume() {
    static const Recorded r = record(kParticles, kSteps, 11);
    return r;
}

struct Particle {
    double x, y, z, vx, vy, vz;
    double rho() const { return std::hypot(x, y); }
    double speed() const { return std::sqrt(vx * vx + vy * vy + vz * vz); }
};

Particle at(const Recorded& r, std::size_t f, std::size_t i) {
    const float* p = &r.xyz[f][3 * i];
    const float* v = &r.velocity[f][3 * i];
    return {p[0], p[1], p[2], v[0], v[1], v[2]};
}

TEST(Jet, FrameAndParticleCounts) {
    const Recorded& r = plume();
    ASSERT_EQ(r.times.size(), kSteps);
    for (std::size_t f = 0; f < kSteps; ++f) {
        EXPECT_EQ(r.xyz[f].size(), 3 * kParticles);
        EXPECT_EQ(r.velocity[f].size(), 3 * kParticles);
    }
    EXPECT_EQ(r.times.front(), 0.0);
    for (std::size_t f = 1; f < kSteps; ++f) EXPECT_GT(r.times[f], r.times[f - 1]);
}

TEST(Jet, AllValuesFinite) {
    const Recorded& r = plume();
    for (std::size_t f = 0; f < kSteps; ++f) {
        EXPECT_TRUE(std::all_of(r.xyz[f].begin(), r.xyz[f].end(),
                                [](float v) { return std::isfinite(v); }));
        EXPECT_TRUE(std::all_of(r.velocity[f].begin(), r.velocity[f].end(),
                                [](float v) { return std::isfinite(v); }));
    }
}

TEST(Jet, SameSeedSameBytesOtherSeedOtherCloud) {
    const Recorded a = record(3000, 10, 5), b = record(3000, 10, 5), c = record(3000, 10, 6);
    EXPECT_EQ(a.times, b.times);
    EXPECT_EQ(a.xyz, b.xyz);
    EXPECT_EQ(a.velocity, b.velocity);
    EXPECT_EQ(a.seed.detail, b.seed.detail);
    EXPECT_NE(a.xyz.front(), c.xyz.front());
}

TEST(Jet, SingleStepIsTheSeedingFrame) {
    const Recorded r = record(500, 1, 1);
    ASSERT_EQ(r.times.size(), 1u);
    EXPECT_EQ(r.times[0], 0.0);
}

TEST(Jet, SeedSphereMatchesTheParticles) {
    const Recorded& r = plume();
    EXPECT_EQ(r.seed.shape, "sphere");
    double c[3] = {0, 0, 0};
    for (std::size_t i = 0; i < kParticles; ++i)
        for (int k = 0; k < 3; ++k) c[k] += r.xyz[0][3 * i + k] / double(kParticles);
    std::vector<double> d(kParticles);
    for (std::size_t i = 0; i < kParticles; ++i)
        d[i] = std::sqrt(std::pow(r.xyz[0][3 * i] - c[0], 2) +
                         std::pow(r.xyz[0][3 * i + 1] - c[1], 2) +
                         std::pow(r.xyz[0][3 * i + 2] - c[2], 2));
    const double radius = *std::max_element(d.begin(), d.end());
    EXPECT_NEAR(4.0 / 3.0 * kPi * radius * radius * radius, r.seed.volume, 0.03 * r.seed.volume);
    // Uniform in the ball: half the particles lie within R / cbrt(2).
    const auto inner =
        std::count_if(d.begin(), d.end(), [&](double v) { return v < radius / std::cbrt(2.0); });
    EXPECT_NEAR(double(inner) / kParticles, 0.5, 0.03);
}

TEST(Jet, CloudRises) {
    const Recorded& r = plume();
    double z0 = 0, z1 = 0;
    for (std::size_t i = 0; i < kParticles; ++i) {
        z0 += at(r, 0, i).z / kParticles;
        z1 += at(r, kSteps - 1, i).z / kParticles;
    }
    EXPECT_GT(z1, z0 + 1.0);
}

TEST(Jet, FourFastStreamsOverTheNozzles) {
    // Early on, the fastest particles in a slab above the floor sit over the four nozzles,
    // which are on the x and y axes.
    const Recorded& r = plume();
    const std::size_t f = kSteps / 3;
    std::vector<std::pair<double, double>> slab;  // speed, azimuth
    for (std::size_t i = 0; i < kParticles; ++i) {
        const Particle p = at(r, f, i);
        if (p.z > 1.0 && p.z < 2.0) slab.emplace_back(p.speed(), std::atan2(p.y, p.x));
    }
    ASSERT_GT(slab.size(), 500u);
    std::sort(slab.begin(), slab.end());
    std::array<int, 4> perNozzle{};
    int near = 0, fast = 0;
    for (std::size_t k = slab.size() * 9 / 10; k < slab.size(); ++k, ++fast) {
        const double a = slab[k].second + 2.0 * kPi + kPi / 4;
        const double off = std::fmod(a, kPi / 2) - kPi / 4;  // from the nearest nozzle axis
        if (std::abs(off) < kPi / 9) {
            ++near;
            ++perNozzle[static_cast<int>(a / (kPi / 2)) % 4];
        }
    }
    EXPECT_GT(double(near) / fast, 0.8);  // uniform azimuths would give 0.44
    for (int count : perNozzle) EXPECT_GT(count, fast / 8);
}

TEST(Jet, StreamsMergeOnTheAxisAbove) {
    // Particles that started in each quadrant (each nozzle's side) share the axis above.
    const Recorded& r = plume();
    std::array<int, 4> perQuadrant{};
    int total = 0;
    for (std::size_t i = 0; i < kParticles; ++i) {
        const Particle start = at(r, 0, i), end = at(r, kSteps - 1, i);
        if (end.rho() >= 0.5 || end.z <= 3.0) continue;
        const int q =
            std::abs(start.x) > std::abs(start.y) ? (start.x > 0 ? 0 : 2) : (start.y > 0 ? 1 : 3);
        ++perQuadrant[q];
        ++total;
    }
    ASSERT_GT(total, 200);
    for (int count : perQuadrant) EXPECT_GT(double(count) / total, 0.15);
}

TEST(Jet, AxisAboveIsFasterThanTheSides) {
    const Recorded& r = plume();
    double axis = 0, sides = 0;
    int nAxis = 0, nSides = 0;
    for (std::size_t i = 0; i < kParticles; ++i) {
        const Particle p = at(r, kSteps - 1, i);
        if (p.rho() < 0.5 && p.z > 2.5) {
            axis += p.speed();
            ++nAxis;
        }
        if (p.rho() > 1.0) {
            sides += p.speed();
            ++nSides;
        }
    }
    ASSERT_GT(nAxis, 100);
    ASSERT_GT(nSides, 100);
    EXPECT_GT(axis / nAxis, 3.0 * sides / nSides);
}

TEST(Jet, RingHeadDrawsInBelowAndSpreadsAbove) {
    // The head vortex pulls the plume towards the axis under it and throws it outwards over it.
    const Recorded& r = plume();
    const std::size_t f = 3 * kSteps / 4;
    double zOut = 0, zIn = 0;
    int nOut = 0, nIn = 0;
    for (std::size_t i = 0; i < kParticles; ++i) {
        const Particle p = at(r, f, i);
        if (p.z < 2.5 || p.rho() < 0.3) continue;
        const double radial = (p.vx * p.x + p.vy * p.y) / p.rho();
        if (radial > 0.3) {
            zOut += p.z;
            ++nOut;
        }
        if (radial < -0.3) {
            zIn += p.z;
            ++nIn;
        }
    }
    ASSERT_GT(nOut, 50);
    ASSERT_GT(nIn, 50);
    EXPECT_GT(zOut / nOut, zIn / nIn + 1.0);
}

}  // namespace
}  // namespace plume::demo
