// SPDX-License-Identifier: MIT
// The CPU bake's inner loop for one instruction set (included by KdeBlockKernel.inl): a tile's
// sums over its list of particles.
#pragma once
#include "KdeSimd.inl"

namespace plume::kernels::detail::PLUME_KDE_ISA {

namespace {

constexpr int kLanes = 16;                // voxels per tile: 2 (x) * 2 (y) * 4 (z)
constexpr std::uint32_t kFlush = 128;     // terms per float sum before it is added into double
constexpr float kFar = 1e4f;              // padding point: q = 1 - |e|^2 < 0, a term of exactly 0

// Lane l of a tile is voxel (x0 + l / 8, y0 + (l / 4) % 2, z0 + l % 4): four z rows of four.
struct TileSums {
    double rho[kLanes], g[3][kLanes];
};

// Lane sums of N vectors, in a fixed pairwise order: out[i] = sum of the lanes of a[i].
template <int N>
inline void laneSums(const V (&a)[N], float (&out)[N]) {
#if defined(__AVX512F__)
    if constexpr (N == 16) {
        // Transposed tree: each step adds halves of two vectors into one (45 instructions in all).
        __m512 b[8], c[4], d[2];
        for (int i = 0; i < 8; ++i)
            b[i] = _mm512_shuffle_f32x4(a[2 * i], a[2 * i + 1], 0x44) + _mm512_shuffle_f32x4(a[2 * i], a[2 * i + 1], 0xEE);
        for (int i = 0; i < 4; ++i)
            c[i] = _mm512_shuffle_f32x4(b[2 * i], b[2 * i + 1], 0x88) + _mm512_shuffle_f32x4(b[2 * i], b[2 * i + 1], 0xDD);
        for (int i = 0; i < 2; ++i)
            d[i] = _mm512_unpacklo_ps(c[2 * i], c[2 * i + 1]) + _mm512_unpackhi_ps(c[2 * i], c[2 * i + 1]);
        const __m512 e = _mm512_unpacklo_ps(d[0], d[1]) + _mm512_unpackhi_ps(d[0], d[1]);
        // Lane 4 k + j of e holds vector k + (0, 8, 4, 12)[j].
        alignas(64) float t[16];
        _mm512_store_ps(t, e);
        for (int k = 0; k < 4; ++k)
            out[k] = t[4 * k], out[k + 8] = t[4 * k + 1], out[k + 4] = t[4 * k + 2], out[k + 12] = t[4 * k + 3];
        return;
    }
#endif
    alignas(64) float t[kWidth];
    for (int i = 0; i < N; ++i) {
        store(t, a[i]);
        for (int w = kWidth / 2; w > 0; w /= 2)
            for (int l = 0; l < w; ++l) t[l] += t[l + w];
        out[i] = t[0];
    }
}

// Voxels of a z row summed per pass over a list: 4 with 32 vector registers (AVX-512), 2 with 16.
constexpr int kRowPass = kWidth == 16 ? 4 : 2;

// Sums eq. 1 (and the q^2 e of eq. 2) over `list` (padded to a multiple of 16 with far points)
// for the tile at (x0, y0, z0). SIMD across particles, along one z row of voxels at a time: the
// row's 1 - ex^2 - ey^2 is shared by its voxels, so a pair costs 6.5 FMA-pipe operations instead
// of 8 (voxels in the lanes), and the sums stay in registers. Each lane sums at most kFlush
// terms in float; the lanes are then added pairwise (at most 4 levels) and the result into
// double: the relative error of a positive sum stays below (kFlush - 1 + 4) 2^-24 = 7.8e-6.
template <bool kGrad>
void accumulate(const List& list, int x0, int y0, int z0, float s, TileSums& out) {
    constexpr int kSums = kGrad ? 4 * kRowPass : kRowPass;  // rho, then gx, gy, gz, per voxel
    const std::uint32_t n = list.n;
    const float* __restrict lx = list.x;
    const float* __restrict ly = list.y;
    const float* __restrict lz = list.z;
    const V one = splat(1.0f), zero = splat(0.0f);
    for (int row = 0; row < 4; ++row)
        for (int c0 = 0; c0 < 4; c0 += kRowPass) {
            const V X = splat(float(x0 + (row >> 1)) * s), Y = splat(float(y0 + (row & 1)) * s);
            V Z[kRowPass];
            for (int c = 0; c < kRowPass; ++c) Z[c] = splat(float(z0 + c0 + c) * s);
            double sum[kSums] = {};
            for (std::uint32_t base = 0; base < n; base += kFlush * kWidth) {
                const std::uint32_t end = minU(n, base + kFlush * kWidth);
                V acc[kSums];
                for (V& v : acc) v = zero;
                // Software-pipelined: the next vector's ex, ey and 1 - ex^2 - ey^2 are computed
                // while this one accumulates (13 % faster with AVX-512 than the plain loop; the
                // list has one vector of far points past its end for the last look-ahead).
                V ex = X - load(lx + base), ey = Y - load(ly + base), pz = load(lz + base);
                V cxy = one - ex * ex - ey * ey;
                for (std::uint32_t j = base + kWidth; j <= end; j += kWidth) {
                    const V exN = X - load(lx + j), eyN = Y - load(ly + j), pzN = load(lz + j);
                    const V cxyN = one - exN * exN - eyN * eyN;
                    for (int c = 0; c < kRowPass; ++c) {
                        const V ez = Z[c] - pz;
                        const V q = vmax(cxy - ez * ez, zero), q2 = q * q;
                        acc[c] += q2 * q;
                        if constexpr (kGrad)
                            acc[kRowPass + c] += q2 * ex, acc[2 * kRowPass + c] += q2 * ey,
                                acc[3 * kRowPass + c] += q2 * ez;
                    }
                    ex = exN, ey = eyN, pz = pzN, cxy = cxyN;
                }
                float part[kSums];
                laneSums(acc, part);
                for (int i = 0; i < kSums; ++i) sum[i] += double(part[i]);
            }
            for (int c = 0; c < kRowPass; ++c) {
                const int lane = row * 4 + c0 + c;
                out.rho[lane] = sum[c];
                if constexpr (kGrad)
                    out.g[0][lane] = sum[kRowPass + c], out.g[1][lane] = sum[2 * kRowPass + c],
                    out.g[2][lane] = sum[3 * kRowPass + c];
            }
        }
}

}  // namespace

}  // namespace plume::kernels::detail::PLUME_KDE_ISA
