// SPDX-License-Identifier: MIT
// The CPU bake's own hard cases: every instruction-set kernel against the float64 reference,
// the gather's tile and sub-block boundaries, particles exactly at distance r of a tile's box,
// reach beyond one block, the dense and sparse binning paths, thread-count independence, and
// 10^6 coincident particles (the float sums' flush bound).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <random>
#include <set>
#include <string>

#include "KdeCompare.h"
#include "plume/kernels/Kde.h"

using namespace plume::kernels;

namespace {

// The shared comparison with the float64 reference (KdeCompare.h).
void expectMatches(const KdeBlocks& got, const KdeBlocks& ref, bool gradient,
                   const std::string& what) {
    plume::kernels::test::expectSameGrid(got, ref, gradient, what.c_str());
}

void expectIdentical(const KdeBlocks& a, const KdeBlocks& b, const std::string& what) {
    ASSERT_EQ(a.origins, b.origins) << what;
    EXPECT_EQ(a.activeVoxels, b.activeVoxels) << what;
    EXPECT_EQ(a.maxDensity, b.maxDensity) << what;
    EXPECT_TRUE(a.density == b.density) << what;
    EXPECT_TRUE(a.gradient == b.gradient) << what;
}

std::vector<double> toDouble(const std::vector<float>& f) {
    return {f.begin(), f.end()};
}

// Selects the block kernel for the scope (PLUME_KDE_ISA); empty: the default choice.
class IsaScope {
  public:
    explicit IsaScope(const char* isa) {
        if (isa)
            setenv("PLUME_KDE_ISA", isa, 1);
        else
            unsetenv("PLUME_KDE_ISA");
    }
    ~IsaScope() { unsetenv("PLUME_KDE_ISA"); }
    IsaScope(const IsaScope&) = delete;
    IsaScope& operator=(const IsaScope&) = delete;
};

std::vector<const char*> isas() {
    std::vector<const char*> out = {"sse2"};
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) out.push_back("avx2");
    if (__builtin_cpu_supports("avx512f")) out.push_back("avx512");
    return out;
}

std::vector<float> normalCloud(std::size_t n, unsigned seed, float sigma) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> d(0.0f, sigma);
    std::vector<float> xyz(3 * n);
    for (float& v : xyz) v = d(rng);
    return xyz;
}

}  // namespace

TEST(KdeBinned, EveryInstructionSetMatchesTheReference) {
    const std::vector<float> xyz = normalCloud(2500, 11, 0.25f);
    for (double div : {4.0, 8.0}) {
        const KdeSettings s{0.2, 0.2 / div, true};
        const KdeBlocks ref = bakeReference(toDouble(xyz), s);
        for (const char* isa : isas()) {
            IsaScope scope(isa);
            expectMatches(bakeBinned(xyz, s), ref, true,
                          std::string(isa) + " r/" + std::to_string(int(div)));
        }
    }
}

TEST(KdeBinned, TileAndSubBlockBoundaries) {
    // h = 1, r = 4: voxel centres on integers; tiles are 2 x 2 x 4 voxels, sub-blocks 4^3.
    // Particles on tile and sub-block faces, on block corners, exactly r from a tile's box (the
    // kernel is 0 there, and just inside it is ~1e-15: still a voxel > 0), and exactly r along a
    // tile corner's diagonal.
    const float r = 4.0f, d = r / std::sqrt(3.0f);
    std::vector<float> xyz = {2.0f,
                              2.0f,
                              4.0f,
                              4.0f,
                              4.0f,
                              4.0f,
                              8.0f,
                              8.0f,
                              8.0f,
                              1.5f,
                              3.5f,
                              3.5f,
                              5.0f + r,
                              2.5f,
                              1.5f,  // exactly r beyond tile x in [4, 5]
                              5.0f + r - 1e-4f,
                              12.5f,
                              9.5f,  // just inside
                              -r,
                              0.0f,
                              0.0f,  // exactly r from voxel (0, 0, 0)
                              3.0f + d,
                              3.0f + d,
                              3.0f + d,  // r along the diagonal of sub-block corner (3, 3, 3)
                              20.0f - d + 1e-4f,
                              20.0f - d,
                              20.0f - d};
    for (const char* isa : isas()) {
        IsaScope scope(isa);
        for (bool grad : {false, true}) {
            const KdeSettings s{r, 1.0, grad};
            const KdeBlocks got = bakeBinned(xyz, s), ref = bakeReference(toDouble(xyz), s);
            expectMatches(got, ref, grad, isa);
            // Every voxel the reference finds > 0 (however small) is > 0 here too, give or take the
            // voxels float rounding puts exactly at r.
            std::size_t missing = 0;
            for (std::size_t b = 0; b < ref.blockCount(); ++b)
                for (int v = 0; v < KdeBlocks::kVoxels; ++v) {
                    const auto& o = ref.origins[b];
                    if (ref.density[b * KdeBlocks::kVoxels + std::size_t(v)] > 0 &&
                        !(got.densityAt(o[0] + (v >> 6), o[1] + ((v >> 3) & 7), o[2] + (v & 7)) >
                          0))
                        ++missing;
                }
            EXPECT_LE(missing, 2u) << isa;
        }
    }
}

TEST(KdeBinned, ReachBeyondOneBlock) {
    // r = 20 voxels: particles three blocks away still reach a block.
    const std::vector<float> xyz = normalCloud(150, 5, 1.0f);
    const KdeSettings s{2.0, 0.1, true};
    expectMatches(bakeBinned(xyz, s), bakeReference(toDouble(xyz), s), true, "r = 20 h");
}

TEST(KdeBinned, DenseAndSparseBinningGiveTheSameBlocks) {
    // One particle 10^4 blocks away makes the occupied blocks' bounding box far too large for a
    // dense grid, so the sorted-key path bins the cloud: its blocks must be bit for bit the same.
    std::vector<float> xyz = normalCloud(3000, 2, 0.3f);
    const KdeSettings s{0.2, 0.025, true};
    KdeBlocks dense = bakeBinned(xyz, s);
    xyz.insert(xyz.end(), {2000.0f, -2000.0f, 2000.0f});
    KdeBlocks sparse = bakeBinned(xyz, s);
    const KdeBlocks lone = bakeBinned(std::vector<float>{2000.0f, -2000.0f, 2000.0f}, s);
    ASSERT_EQ(sparse.blockCount(), dense.blockCount() + lone.blockCount());
    // Blocks come in ascending origin order: the far particle's (x = +2000) come last.
    sparse.origins.resize(dense.blockCount());
    sparse.density.resize(dense.density.size());
    sparse.gradient.resize(dense.gradient.size());
    sparse.activeVoxels -= lone.activeVoxels;
    expectIdentical(sparse, dense, "sparse vs dense");
}

TEST(KdeBinned, ThreadCountDoesNotChangeABit) {
    const std::vector<float> xyz = normalCloud(20000, 3, 0.3f);
    const KdeSettings s{0.1, 0.0125, true};
    const KdeBlocks all = bakeBinned(xyz, s);
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    expectIdentical(bakeBinned(xyz, s), all, "1 thread vs all");
}

TEST(KdeBinned, ParticlesThatCannotBePlacedAreSkipped) {
    // Not finite, or beyond +-(2^20 - 2) blocks of 8 voxels on one axis: skipped and counted.
    const float h = 0.01f, beyond = float(h * 8 * double(1 << 20));
    const std::vector<float> xyz = {0.0f,   0.0f,     0.0f, std::nanf(""), 0.0f,    0.0f,
                                    0.0f,   INFINITY, 0.0f, 0.0f,          0.0f,    -INFINITY,
                                    beyond, 0.0f,     0.0f, 0.0f,          -beyond, 0.0f};
    for (const char* isa : isas()) {
        IsaScope scope(isa);
        std::size_t skipped = 0;
        const KdeBlocks b = bakeBinned(xyz, {0.05, h, false}, &skipped);
        EXPECT_EQ(skipped, 5u) << isa;
        EXPECT_NEAR(b.maxDensity, 1.0, 1e-12) << isa;
    }
}

TEST(KdeBinned, AMillionCoincidentParticles) {
    // 10^6 equal terms in every voxel: float partial sums of at most 128 terms, flushed into
    // double, keep the relative error below (128 - 1) 2^-24 = 7.6e-6.
    const std::size_t n = 1000000;
    const double h = 0.1, r = 0.25, p = 0.123;
    std::vector<float> xyz(3 * n, float(p));
    for (const char* isa : isas()) {
        IsaScope scope(isa);
        const KdeBlocks b = bakeBinned(xyz, {r, h, true});
        const double pf = double(float(p));
        for (int i = 0; i < 4; ++i) {  // voxels (i, 1, 1) * h
            const double dx = i * h - pf, d = 1 * h - pf, d2 = dx * dx + 2 * d * d;
            const double q = d2 < r * r ? 1 - d2 / (r * r) : 0.0;
            const double rho = double(n) * q * q * q;
            EXPECT_NEAR(b.densityAt(i, 1, 1), rho, 1e-5 * b.maxDensity) << isa << " voxel " << i;
        }
        const double d = 1 * h - pf, d2 = 3 * d * d, q = 1 - d2 / (r * r);
        EXPECT_NEAR(b.maxDensity, double(n) * q * q * q, 1e-5 * double(n) * q * q * q) << isa;
        double maxGrad = 0;
        for (float g : b.gradient) maxGrad = std::max(maxGrad, double(std::abs(g)));
        const double expectedGrad =
            double(n) * 6.0 / (r * r) * q * q * std::abs(d);  // at voxel (1, 1, 1)
        for (std::size_t k = 0; k < b.blockCount(); ++k)
            if (b.origins[k] == std::array<std::int32_t, 3>{0, 0, 0}) {
                const std::size_t v = (1 << 6) | (1 << 3) | 1;
                for (int c = 0; c < 3; ++c)
                    EXPECT_NEAR(b.gradient[3 * (k * KdeBlocks::kVoxels + v) + std::size_t(c)],
                                expectedGrad, 1e-4 * maxGrad)
                        << isa;
            }
    }
}
