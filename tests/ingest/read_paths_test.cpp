// SPDX-License-Identifier: MIT
// The one-pass read paths of issue 15 against scalar references: separate x, y, z and
// interleaved rows give the same step bit for bit (float and double, odd chunk sizes so the
// vector kernels' unaligned heads and tails are hit, NaN rows dropped in either), 2-D rows get
// z = 0, and the id order noted per chunk (readIdChunks) agrees with ids()' own pass, also
// for ids that increase within each chunk but not across them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "Readers.h"
#include "plume/ingest/Reader.h"

using namespace plume::ingest;

namespace {

template <class T>
std::vector<T> cloud(std::size_t n, std::uint64_t seed) {
    std::vector<T> v(3 * n);
    for (std::size_t i = 0; i < v.size(); ++i) {
        seed ^= seed << 13, seed ^= seed >> 7, seed ^= seed << 17;
        v[i] = T(1e3) + T(double(seed >> 11) / double(1ull << 53)) * T(7.5);
    }
    return v;
}

constexpr std::size_t kChunks[] = {1, 3, 4097, 1000, 65536, 7};

// Feeds rows (interleaved xyz) to an assembler in the chunks above, as x, y, z or as rows.
template <class T>
ParticleStep assemble(const std::vector<T>& rows, bool asRows) {
    const std::size_t n = rows.size() / 3;
    StepAssembler a(0, 0.0, n, "test");
    std::vector<T> x, y, z;
    std::size_t first = 0;
    for (std::size_t k = 0; first < n; k = (k + 1) % std::size(kChunks)) {
        const std::size_t m = std::min(kChunks[k], n - first);
        if (asRows) {
            a.positionRows(first, rows.data() + 3 * first, 3, m);
        } else {
            x.resize(m), y.resize(m), z.resize(m);
            for (std::size_t i = 0; i < m; ++i)
                x[i] = rows[3 * (first + i)], y[i] = rows[3 * (first + i) + 1],
                z[i] = rows[3 * (first + i) + 2];
            a.positions(first, x.data(), y.data(), z.data(), m);
        }
        first += m;
    }
    return a.finish();
}

template <class T>
void checkAgainstReference(const std::vector<T>& rows, std::size_t nanRows) {
    const ParticleStep s = assemble(rows, false), r = assemble(rows, true);
    EXPECT_EQ(s.offsets, r.offsets);
    EXPECT_EQ(s.origin, r.origin);
    EXPECT_EQ(s.bounds.lo, r.bounds.lo);
    EXPECT_EQ(s.bounds.hi, r.bounds.hi);
    EXPECT_EQ(s.droppedNonFinite, nanRows);
    EXPECT_EQ(r.droppedNonFinite, nanRows);
    // The scalar rule: offset = the difference to the origin, rounded to float once.
    std::size_t k = 0;
    for (std::size_t i = 0; i < rows.size() / 3; ++i) {
        const T* p = rows.data() + 3 * i;
        if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) continue;
        for (int a = 0; a < 3; ++a)
            ASSERT_EQ(s.offsets[3 * k + std::size_t(a)],
                      static_cast<float>(double(p[a]) - s.origin[a]))
                << "row " << i << " axis " << a;
        ++k;
    }
    EXPECT_EQ(k, s.count());
}

}  // namespace

TEST(ReadPaths, FloatRowsAndArraysMatchTheScalarRule) {
    checkAgainstReference(cloud<float>(150001, 3), 0);
}

TEST(ReadPaths, DoubleRowsAndArraysMatchTheScalarRule) {
    checkAgainstReference(cloud<double>(150001, 4), 0);
}

TEST(ReadPaths, NonFiniteRowsAreDroppedOnEitherPath) {
    auto rows = cloud<float>(90000, 5);
    const float bad[] = {std::numeric_limits<float>::quiet_NaN(),
                         std::numeric_limits<float>::infinity(),
                         -std::numeric_limits<float>::infinity()};
    const std::size_t at[] = {2, 70000, 70001, 89999};  // in a short chunk, a long one, the last
    for (std::size_t k = 0; k < std::size(at); ++k) rows[3 * at[k] + k % 3] = bad[k % 3];
    checkAgainstReference(rows, std::size(at));
}

TEST(ReadPaths, NonFiniteDoubleRowsAreDroppedOnEitherPath) {  // the fused double kernel
    auto rows = cloud<double>(90000, 6);
    const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                          std::numeric_limits<double>::infinity(),
                          -std::numeric_limits<double>::infinity()};
    const std::size_t at[] = {1, 65537, 70001, 89998};
    for (std::size_t k = 0; k < std::size(at); ++k) rows[3 * at[k] + k % 3] = bad[k % 3];
    checkAgainstReference(rows, std::size(at));
}

TEST(ReadPaths, TwoDimensionalRowsGetZeroZ) {
    std::vector<float> rows2{1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f, 8.f, 9.f, 10.f};
    StepAssembler a(0, 0.0, 5, "test");
    a.positionRows(0, rows2.data(), 2, 5);
    const ParticleStep s = a.finish();
    ASSERT_EQ(s.count(), 5u);
    for (std::size_t i = 0; i < 5; ++i) {
        EXPECT_EQ(s.position(i).x, rows2[2 * i]);
        EXPECT_EQ(s.position(i).y, rows2[2 * i + 1]);
        EXPECT_EQ(s.position(i).z, 0.0);
    }
}

TEST(ReadPaths, IdOrderNotedPerChunkAgreesWithTheOwnPass) {
    const std::size_t n = 3 * kChunkRows + 11;
    std::vector<float> xyz(3 * n, 1.0f);
    auto duplicates = [&](const std::vector<std::int64_t>& ids, bool noted) {
        StepAssembler a(0, 0.0, n, "test");
        a.positions(0, xyz.data(), xyz.data() + n, xyz.data() + 2 * n, n);
        std::vector<std::int64_t> buf(n);
        StepAssembler::IdOrder order;
        readIdChunks(n, buf.data(), order, [&](std::size_t f, std::size_t m, std::int64_t* p) {
            std::copy_n(ids.data() + f, m, p);
            return std::size_t(0);
        });
        EXPECT_EQ(buf, ids);
        a.ids(std::move(buf), 0, noted ? &order : nullptr);
        return a.finish().duplicateIds;
    };
    std::vector<std::int64_t> up(n), down(n), sawtooth(n);
    for (std::size_t i = 0; i < n; ++i) {
        up[i] = std::int64_t(i) * 3 - 5;
        down[i] = std::int64_t(n - i);
        sawtooth[i] = std::int64_t(i % kChunkRows);  // increasing in each chunk: 3 repeats each
    }
    for (const bool noted : {false, true}) {
        EXPECT_EQ(duplicates(up, noted), 0u);
        EXPECT_EQ(duplicates(down, noted), 0u);
        EXPECT_EQ(duplicates(sawtooth, noted), n - kChunkRows);
        auto one = up;
        one[kChunkRows] = one[kChunkRows - 1];  // a repeat across a chunk boundary
        EXPECT_EQ(duplicates(one, noted), 1u);
    }
}
