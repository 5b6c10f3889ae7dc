// SPDX-License-Identifier: MIT
// The synthetic benchmark flow: its closed form (positions in the torus, velocity = the time
// derivative of the positions), determinism, and the file writeDemo writes from it, slab by
// slab, contiguous or chunked, read back through the H5Part reader.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "plume/demo/Demo.h"
#include "plume/ingest/Dataset.h"

namespace plume::demo {
namespace {

struct Frames {
    std::vector<double> times;
    std::vector<std::vector<float>> xyz, velocity;
};

Frames record(std::size_t particles, std::size_t steps, std::uint64_t seed) {
    Frames f;
    generate("synthetic", {.particles = particles, .steps = steps, .seed = seed},
             [&](const Frame& frame) {
                 f.times.push_back(frame.time);
                 f.xyz.emplace_back(frame.xyz.begin(), frame.xyz.end());
                 f.velocity.emplace_back(frame.velocity.begin(), frame.velocity.end());
             });
    return f;
}

TEST(Synthetic, NotInTheDefaultSetAndDescribedAsSynthetic) {
    const auto& all = demos();
    const auto it = std::find_if(all.begin(), all.end(),
                                 [](const DemoSpec& d) { return d.name == "synthetic"; });
    ASSERT_NE(it, all.end());
    EXPECT_FALSE(it->inDefaultSet);
    EXPECT_NE(it->description.find("not a simulation"), std::string::npos);
}

TEST(Synthetic, ParticlesStayInTheTorus) {
    const Frames f = record(5000, 4, 3);
    ASSERT_EQ(f.xyz.size(), 4u);
    for (const auto& xyz : f.xyz) {
        ASSERT_EQ(xyz.size(), 3u * 5000);
        for (std::size_t i = 0; i < 5000; ++i) {
            const double x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
            const double ring = std::hypot(x, y) - 1.0;
            EXPECT_LE(ring * ring + z * z, 0.35 * 0.35 * (1 + 1e-5)) << "particle " << i;
        }
    }
}

TEST(Synthetic, VelocityIsTheTimeDerivativeOfThePositions) {
    const Frames f = record(2000, 3, 5);
    const double dt = f.times[2] - f.times[1];
    ASSERT_GT(dt, 0);
    double worst = 0, typical = 0;
    for (std::size_t k = 0; k < 3 * 2000; ++k) {
        const double central = (double(f.xyz[2][k]) - double(f.xyz[0][k])) / (2 * dt);
        worst = std::max(worst, std::abs(central - double(f.velocity[1][k])));
        typical = std::max(typical, std::abs(double(f.velocity[1][k])));
    }
    EXPECT_GT(typical, 0.5);           // it moves
    EXPECT_LT(worst, 0.01 * typical);  // O(dt^2) of a rotation with rates up to 2
}

TEST(Synthetic, SameSeedSameFramesOtherSeedOthers) {
    const Frames a = record(1000, 2, 11), b = record(1000, 2, 11), c = record(1000, 2, 12);
    EXPECT_EQ(a.xyz, b.xyz);
    EXPECT_NE(a.xyz[0], c.xyz[0]);
    EXPECT_NE(a.xyz[0], a.xyz[1]);  // and the steps differ
}

// The layout of x in the first step: H5D_CONTIGUOUS or H5D_CHUNKED.
H5D_layout_t layoutOfX(const std::filesystem::path& path) {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, "/Step#0/x", H5P_DEFAULT);
    const hid_t p = H5Dget_create_plist(d);
    const H5D_layout_t l = H5Pget_layout(p);
    H5Pclose(p), H5Dclose(d), H5Fclose(f);
    return l;
}

TEST(Synthetic, FileHoldsTheFramesContiguousOrChunked) {
    const auto dir = std::filesystem::temp_directory_path() / "plume-synthetic-test";
    std::filesystem::remove_all(dir);
    // More rows than a slab (4 Mi) would take long here; 3 steps of 70,000 rows still check
    // the per-slab ids and the step boundaries.
    constexpr std::size_t kN = 70000;
    const Frames ref = record(kN, 3, 9);
    for (const std::size_t chunk : {std::size_t(0), std::size_t(16384)}) {
        for (const bool velocity : {false, true}) {
            const auto path = writeDemo(
                "synthetic",
                {.particles = kN, .steps = 3, .seed = 9, .chunkRows = chunk, .velocity = velocity},
                dir / (std::to_string(chunk) + (velocity ? "v" : "")));
            EXPECT_EQ(layoutOfX(path), chunk ? H5D_CHUNKED : H5D_CONTIGUOUS);
            const auto ds = ingest::Dataset::open(path.string());
            ASSERT_EQ(ds.stepCount(), 3u);
            EXPECT_TRUE(ds.seedVolume().has_value());
            for (std::size_t k = 0; k < 3; ++k) {
                ingest::ParticleStep s;
                ingest::ReadRequest req{.ids = true};
                if (velocity) req.attributes = {"velocity"};
                ds.readStep(k, req, s);
                ASSERT_EQ(s.count(), kN);
                EXPECT_DOUBLE_EQ(s.time, ref.times[k]);
                ASSERT_TRUE(s.idsFromFile);
                for (std::size_t i = 0; i < kN; i += 997) {
                    EXPECT_EQ(s.ids[i], std::int64_t(i));
                    for (int a = 0; a < 3; ++a)
                        EXPECT_NEAR(s.position(i)[a], ref.xyz[k][3 * i + std::size_t(a)],
                                    2.5e-7);  // float offsets within 1.35 of the origin
                }
                if (velocity) {
                    const auto* v = s.attribute("velocity");
                    ASSERT_NE(v, nullptr);
                    ASSERT_EQ(v->components, 3);
                    EXPECT_EQ(v->values, ref.velocity[k]);
                } else {
                    EXPECT_EQ(s.attributes.size(), 0u);
                }
            }
        }
    }
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace plume::demo
