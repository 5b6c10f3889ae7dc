// SPDX-License-Identifier: MIT
// The karman demo: counts, determinism, the seed cylinder, and the vortex street itself
// (backflow behind the body, vortices convecting downstream with alternating cross-flow).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "plume/demo/Demo.h"

namespace plume::demo {
namespace {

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
    r.seed = generate("karman", options, [&](const Frame& frame) {
        r.times.push_back(frame.time);
        r.xyz.emplace_back(frame.xyz.begin(), frame.xyz.end());
        r.velocity.emplace_back(frame.velocity.begin(), frame.velocity.end());
    });
    return r;
}

constexpr std::size_t kParticles = 6000;
constexpr std::size_t kSteps = 40;

// One run shared by the tests that only read it: the grid cost does not shrink with the count.
const Recorded& street() {
    static const Recorded r = record(kParticles, kSteps, 7);
    return r;
}

TEST(Karman, FrameAndParticleCounts) {
    const Recorded& r = street();
    ASSERT_EQ(r.times.size(), kSteps);
    for (std::size_t f = 0; f < kSteps; ++f) {
        EXPECT_EQ(r.xyz[f].size(), 3 * kParticles);
        EXPECT_EQ(r.velocity[f].size(), 3 * kParticles);
    }
    EXPECT_EQ(r.times.front(), 0.0);
    for (std::size_t f = 1; f < kSteps; ++f) EXPECT_GT(r.times[f], r.times[f - 1]);
}

TEST(Karman, AllValuesFinite) {
    const Recorded& r = street();
    for (std::size_t f = 0; f < kSteps; ++f) {
        EXPECT_TRUE(std::all_of(r.xyz[f].begin(), r.xyz[f].end(),
                                [](float v) { return std::isfinite(v); }));
        EXPECT_TRUE(std::all_of(r.velocity[f].begin(), r.velocity[f].end(),
                                [](float v) { return std::isfinite(v); }));
    }
}

TEST(Karman, SameSeedSameBytesOtherSeedOtherCloud) {
    const Recorded a = record(2000, 8, 3), b = record(2000, 8, 3), c = record(2000, 8, 4);
    EXPECT_EQ(a.times, b.times);
    EXPECT_EQ(a.xyz, b.xyz);
    EXPECT_EQ(a.velocity, b.velocity);
    EXPECT_EQ(a.seed.detail, b.seed.detail);
    EXPECT_NE(a.xyz.front(), c.xyz.front());
    EXPECT_EQ(a.seed.volume, c.seed.volume);
}

TEST(Karman, SingleStepIsTheSeedingFrame) {
    const Recorded r = record(500, 1, 1);
    ASSERT_EQ(r.times.size(), 1u);
    EXPECT_EQ(r.times[0], 0.0);
}

TEST(Karman, SeedCylinderMatchesTheParticles) {
    const Recorded& r = street();
    EXPECT_EQ(r.seed.shape, "cylinder");
    const std::vector<float>& p = r.xyz.front();
    double cx = 0, cy = 0, zMin = 1e9, zMax = -1e9;
    for (std::size_t i = 0; i < kParticles; ++i) {
        cx += p[3 * i] / double(kParticles);
        cy += p[3 * i + 1] / double(kParticles);
        zMin = std::min<double>(zMin, p[3 * i + 2]);
        zMax = std::max<double>(zMax, p[3 * i + 2]);
    }
    double r2Max = 0;
    std::vector<double> r2(kParticles);
    for (std::size_t i = 0; i < kParticles; ++i) {
        r2[i] = std::pow(p[3 * i] - cx, 2) + std::pow(p[3 * i + 1] - cy, 2);
        r2Max = std::max(r2Max, r2[i]);
    }
    const double volume = 3.14159265358979 * r2Max * (zMax - zMin);
    EXPECT_NEAR(volume, r.seed.volume, 0.02 * r.seed.volume);
    // Uniform in the disc: half the particles lie within radius R / sqrt(2).
    const auto inner =
        std::count_if(r2.begin(), r2.end(), [&](double v) { return v < 0.5 * r2Max; });
    EXPECT_NEAR(double(inner) / kParticles, 0.5, 0.03);
    // The seed region lies wholly downstream of the body (radius 1 on the z axis).
    EXPECT_GT(cx - std::sqrt(r2Max), 1.0);
}

TEST(Karman, NoParticleInsideTheObstacle) {
    const Recorded& r = street();
    for (std::size_t f = 0; f < kSteps; ++f)
        for (std::size_t i = 0; i < kParticles; ++i) {
            const double x = r.xyz[f][3 * i], y = r.xyz[f][3 * i + 1];
            ASSERT_GE(x * x + y * y, 1.0 - 1e-5) << "frame " << f << " particle " << i;
        }
}

TEST(Karman, FlowIsPlanarZIsCarried) {
    const Recorded& r = street();
    for (std::size_t f = 1; f < kSteps; ++f)
        for (std::size_t i = 0; i < kParticles; ++i) {
            ASSERT_EQ(r.xyz[f][3 * i + 2], r.xyz[0][3 * i + 2]);
            ASSERT_EQ(r.velocity[f][3 * i + 2], 0.0f);
        }
}

TEST(Karman, BackflowBehindTheCylinder) {
    // Some frame has a good share of the near-wake particles moving upstream.
    const Recorded& r = street();
    double best = 0;
    for (std::size_t f = 0; f < kSteps; ++f) {
        int inWake = 0, upstream = 0;
        for (std::size_t i = 0; i < kParticles; ++i) {
            const float x = r.xyz[f][3 * i], y = r.xyz[f][3 * i + 1];
            if (x > 1.0f && x < 3.0f && std::abs(y) < 1.0f) {
                ++inWake;
                upstream += r.velocity[f][3 * i] < 0.0f;
            }
        }
        if (inWake >= 20) best = std::max(best, double(upstream) / inWake);
    }
    EXPECT_GT(best, 0.3);
}

TEST(Karman, CloudConvectsDownstream) {
    const Recorded& r = street();
    auto meanAndMax = [&](std::size_t f) {
        double mean = 0, hi = -1e9;
        for (std::size_t i = 0; i < kParticles; ++i) {
            mean += r.xyz[f][3 * i] / double(kParticles);
            hi = std::max<double>(hi, r.xyz[f][3 * i]);
        }
        return std::pair{mean, hi};
    };
    const auto [mean0, max0] = meanAndMax(0);
    const auto [meanEnd, maxEnd] = meanAndMax(kSteps - 1);
    EXPECT_GT(meanEnd, mean0 + 15.0);
    EXPECT_GT(maxEnd, max0 + 20.0);
}

TEST(Karman, CrossFlowAlternatesAlongTheStreet) {
    // Between staggered vortices of opposite sign the cross-stream velocity near the centre
    // line flips sign from one vortex to the next.
    const Recorded& r = street();
    for (std::size_t f : {kSteps / 2, kSteps - 1}) {
        std::vector<int> signs;
        for (int bin = 4; bin < 40; ++bin) {
            double sum = 0;
            int count = 0;
            for (std::size_t i = 0; i < kParticles; ++i) {
                const float x = r.xyz[f][3 * i], y = r.xyz[f][3 * i + 1];
                if (x >= bin && x < bin + 1 && std::abs(y) < 0.75f) {
                    sum += r.velocity[f][3 * i + 1];
                    ++count;
                }
            }
            if (count >= 5 && std::abs(sum / count) > 0.1) signs.push_back(sum > 0 ? 1 : -1);
        }
        int flips = 0;
        for (std::size_t k = 1; k < signs.size(); ++k) flips += signs[k] != signs[k - 1];
        EXPECT_GE(flips, 3) << "frame " << f;
    }
}

}  // namespace
}  // namespace plume::demo
