// SPDX-License-Identifier: MIT
// Positions as a double origin plus float offsets: a tiny cloud far from zero keeps its
// shape, which plain float positions would not.
#include <gtest/gtest.h>

#include <cmath>

#include "TestFiles.h"
#include "plume/ingest/Dataset.h"

using namespace plume::ingest;

TEST(Precision, TinyCloudAtHugeOffsetKeepsItsShape) {
    plume::test::TempDir dir;
    const std::string path = dir.file("offset.h5part");
    const double offset = 1e8, extent = 1e-3;
    std::vector<double> xyz;
    for (int i = 0; i < 1000; ++i) {
        const double u = (i % 10) / 9.0, v = ((i / 10) % 10) / 9.0, w = (i / 100) / 9.0;
        xyz.insert(xyz.end(), {offset + extent * u, -offset + extent * v, offset * 3 + extent * w});
    }
    {
        plume::test::H5Builder b(path);
        plume::test::addH5PartStep(b, "/Step#0", xyz, 0.0);
    }
    const ParticleStep s = Dataset::open(path).readStep(0);
    ASSERT_EQ(s.count(), 1000u);
    double worst = 0;
    for (std::size_t i = 0; i < s.count(); ++i)
        for (int c = 0; c < 3; ++c)
            worst = std::max(worst, std::abs(s.position(i)[c] - xyz[3 * i + std::size_t(c)]));
    // Float offsets within 1e-3 of the origin: rounding <= 2^-24 * 1e-3 ~ 6e-11.
    EXPECT_LT(worst, 1e-10);
    // Bounds are exact in double: the stored values' own min and max.
    double lo = xyz[0], hi = xyz[0];
    for (std::size_t i = 0; i < 1000; ++i)
        lo = std::min(lo, xyz[3 * i]), hi = std::max(hi, xyz[3 * i]);
    EXPECT_EQ(s.bounds.lo.x, lo);
    EXPECT_EQ(s.bounds.hi.x, hi);
    EXPECT_NEAR(s.bounds.size().z, extent, 1e-7);  // the file's own doubles are 6e-8 apart at 3e8
    // What a float position would have done: 1e8 rounds to a multiple of 8.
    EXPECT_EQ(static_cast<float>(offset + extent), static_cast<float>(offset));
    // Distinct particles stay distinct.
    EXPECT_NE(s.position(0).x, s.position(1).x);
}
