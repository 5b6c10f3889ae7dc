// SPDX-License-Identifier: MIT
// The CPU bake's vector toolkit for one instruction set (included by KdeBlockKernel.inl): the
// native float vector, and lists of points filtered by distance to a box, compacted with AVX-512
// compress, an AVX2 permutation table, or scalar stores.
#pragma once
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

namespace plume::kernels::detail::PLUME_KDE_ISA {

namespace {

#if defined(__AVX512F__)
// GCC 12 flags _mm512_max_ps's own _mm512_undefined_ps as maybe uninitialised.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
using V = __m512;
constexpr int kWidth = 16;
inline V splat(float s) { return _mm512_set1_ps(s); }
inline V vmax(V a, V b) { return _mm512_max_ps(a, b); }
inline V load(const float* p) { return _mm512_loadu_ps(p); }
inline void store(float* p, V v) { _mm512_storeu_ps(p, v); }
#elif defined(__AVX__)
using V = __m256;
constexpr int kWidth = 8;
inline V splat(float s) { return _mm256_set1_ps(s); }
inline V vmax(V a, V b) { return _mm256_max_ps(a, b); }
inline V load(const float* p) { return _mm256_loadu_ps(p); }
inline void store(float* p, V v) { _mm256_storeu_ps(p, v); }
#else
using V = __m128;
constexpr int kWidth = 4;
inline V splat(float s) { return _mm_set1_ps(s); }
inline V vmax(V a, V b) { return _mm_max_ps(a, b); }
inline V load(const float* p) { return _mm_loadu_ps(p); }
inline void store(float* p, V v) { _mm_storeu_ps(p, v); }
#endif

// Filters keep a little more than r: a pair they keep and the kernel finds out of reach adds
// exactly 0, a pair they dropped in reach would be lost.
constexpr float kFilterLimit = 1.0f + 1e-5f;

struct List {
    float* x;
    float* y;
    float* z;
    std::uint32_t n;
};

inline std::uint32_t minU(std::uint32_t a, std::uint32_t b) { return a < b ? a : b; }
inline float max0(float a, float b) { return a > b ? a : b; }  // maxss

// Compaction of the lanes a filter keeps: a load of up to kWidth points, a mask of the kept
// ones, and a store that packs them at the front (all kWidth floats are written).
#if defined(__AVX512F__)
#define PLUME_KDE_VECTOR_FILTER 1
using Keep = __mmask16;
inline V loadPart(const float* p, std::uint32_t rem) {
    return _mm512_maskz_loadu_ps(rem >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << rem) - 1), p);
}
inline Keep keepBelow(V d2, V lim, std::uint32_t rem) {
    return _mm512_mask_cmp_ps_mask(rem >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << rem) - 1), d2, lim, _CMP_LT_OQ);
}
// Compress in a register, then a plain store: the memory form is slow on AMD.
inline void storeKept(float* p, Keep k, V v) { _mm512_storeu_ps(p, _mm512_maskz_compress_ps(k, v)); }
inline std::uint32_t keptCount(Keep k) { return std::uint32_t(__builtin_popcount(k)); }
#elif defined(__AVX2__)
#define PLUME_KDE_VECTOR_FILTER 1
using Keep = int;
// For each 8-bit mask, the indices of its set bits, 4 bits each: a permutation packs the lanes.
struct CompressTable {
    std::uint32_t index[256];
};
constexpr CompressTable makeCompressTable() {
    CompressTable t{};
    for (int m = 0; m < 256; ++m) {
        std::uint32_t packed = 0;
        int k = 0;
        for (int b = 0; b < 8; ++b)
            if (m >> b & 1) packed |= std::uint32_t(b) << (4 * k++);
        t.index[m] = packed;
    }
    return t;
}
constexpr CompressTable kCompress = makeCompressTable();
inline __m256i laneIndex() { return _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7); }
inline V loadPart(const float* p, std::uint32_t rem) {
    if (rem >= 8) return _mm256_loadu_ps(p);
    return _mm256_maskload_ps(p, _mm256_cmpgt_epi32(_mm256_set1_epi32(int(rem)), laneIndex()));
}
inline Keep keepBelow(V d2, V lim, std::uint32_t rem) {
    return _mm256_movemask_ps(_mm256_cmp_ps(d2, lim, _CMP_LT_OQ)) & (rem >= 8 ? 0xFF : (1 << rem) - 1);
}
inline void storeKept(float* p, Keep k, V v) {
    const __m256i idx = _mm256_srlv_epi32(_mm256_set1_epi32(int(kCompress.index[k])),
                                          _mm256_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28)) &
                        _mm256_set1_epi32(7);
    _mm256_storeu_ps(p, _mm256_permutevar8x32_ps(v, idx));
}
inline std::uint32_t keptCount(Keep k) { return std::uint32_t(__builtin_popcount(unsigned(k))); }
#endif

// Appends to `dst` the points of (sx, sy, sz)[0, n) (moved by `off`, then scaled, when kMove)
// whose squared distance to the box [lo, hi] is below kFilterLimit. `dst` has 16 floats of room
// beyond what it can receive.
template <bool kMove>
void filter(const float* __restrict sx, const float* __restrict sy, const float* __restrict sz, std::uint32_t n,
            const float* off, float scale, const float lo[3], const float hi[3], List& dst) {
    float* __restrict dx = dst.x;
    float* __restrict dy = dst.y;
    float* __restrict dz = dst.z;
    std::uint32_t count = dst.n;
#if defined(PLUME_KDE_VECTOR_FILTER)
    const V zero = splat(0.0f), lim = splat(kFilterLimit), s = splat(scale);
    const V lx = splat(lo[0]), ly = splat(lo[1]), lz = splat(lo[2]);
    const V hx = splat(hi[0]), hy = splat(hi[1]), hz = splat(hi[2]);
    V ox = zero, oy = zero, oz = zero;
    if constexpr (kMove) ox = splat(off[0]), oy = splat(off[1]), oz = splat(off[2]);
    for (std::uint32_t i = 0; i < n; i += kWidth) {
        const std::uint32_t rem = n - i;
        V x = loadPart(sx + i, rem), y = loadPart(sy + i, rem), z = loadPart(sz + i, rem);
        if constexpr (kMove) x = (x + ox) * s, y = (y + oy) * s, z = (z + oz) * s;
        const V ex = vmax(vmax(lx - x, x - hx), zero), ey = vmax(vmax(ly - y, y - hy), zero),
                ez = vmax(vmax(lz - z, z - hz), zero);
        const Keep keep = keepBelow(ex * ex + ey * ey + ez * ez, lim, rem);
        storeKept(dx + count, keep, x), storeKept(dy + count, keep, y), storeKept(dz + count, keep, z);
        count += keptCount(keep);
    }
#else
    for (std::uint32_t i = 0; i < n; ++i) {
        float x = sx[i], y = sy[i], z = sz[i];
        if constexpr (kMove) x = (x + off[0]) * scale, y = (y + off[1]) * scale, z = (z + off[2]) * scale;
        const float ex = max0(max0(lo[0] - x, x - hi[0]), 0.0f), ey = max0(max0(lo[1] - y, y - hi[1]), 0.0f),
                    ez = max0(max0(lo[2] - z, z - hi[2]), 0.0f);
        dx[count] = x, dy[count] = y, dz[count] = z;
        count += ex * ex + ey * ey + ez * ez < kFilterLimit ? 1u : 0u;
    }
#endif
    dst.n = count;
}

// Lists of points side by side in one buffer: list b's x, y, z start at base + (3 b + c) stride.
struct ListSet {
    float* base;
    std::uint32_t stride;
    List operator[](int b) const {
        float* p = base + std::size_t(3 * b) * stride;
        return {p, p + stride, p + 2 * std::size_t(stride), 0};
    }
};

// Splits `src` among the boxes xr[i] x yr[j] x zr[k] (ranges of scaled coordinates): list
// (i * NY + j) * NZ + k of `dst` gets the points within kFilterLimit of its box, in order (a point
// may go to several). One pass tests all boxes; each list has room for src.n + 16 points.
template <int NX, int NY, int NZ>
void split(const List& src, const float (&xr)[NX][2], const float (&yr)[NY][2], const float (&zr)[NZ][2],
           const ListSet& dst, std::uint32_t (&count)[NX * NY * NZ]) {
    constexpr int kBoxes = NX * NY * NZ;
    std::uint32_t cnt[kBoxes] = {};
    float* const base = dst.base;
    const std::size_t stride = dst.stride;
    const float* __restrict sx = src.x;
    const float* __restrict sy = src.y;
    const float* __restrict sz = src.z;
    const std::uint32_t n = src.n;
#if defined(PLUME_KDE_VECTOR_FILTER)
    const V zero = splat(0.0f), lim = splat(kFilterLimit);
    for (std::uint32_t i = 0; i < n; i += kWidth) {
        const std::uint32_t rem = n - i;
        const V x = loadPart(sx + i, rem), y = loadPart(sy + i, rem), z = loadPart(sz + i, rem);
        V ex[NX], ey[NY], ez[NZ];
        for (int a = 0; a < NX; ++a) {
            const V d = vmax(vmax(splat(xr[a][0]) - x, x - splat(xr[a][1])), zero);
            ex[a] = d * d;
        }
        for (int a = 0; a < NY; ++a) {
            const V d = vmax(vmax(splat(yr[a][0]) - y, y - splat(yr[a][1])), zero);
            ey[a] = d * d;
        }
        for (int a = 0; a < NZ; ++a) {
            const V d = vmax(vmax(splat(zr[a][0]) - z, z - splat(zr[a][1])), zero);
            ez[a] = d * d;
        }
        for (int a = 0; a < NX; ++a)
            for (int b = 0; b < NY; ++b) {
                const V exy = ex[a] + ey[b];
                for (int c = 0; c < NZ; ++c) {
                    const int box = (a * NY + b) * NZ + c;
                    const Keep keep = keepBelow(exy + ez[c], lim, rem);
                    float* p = base + std::size_t(3 * box) * stride + cnt[box];
                    storeKept(p, keep, x), storeKept(p + stride, keep, y), storeKept(p + 2 * stride, keep, z);
                    cnt[box] += keptCount(keep);
                }
            }
    }
#else
    for (std::uint32_t i = 0; i < n; ++i) {
        const float x = sx[i], y = sy[i], z = sz[i];
        float ex[NX], ey[NY], ez[NZ];
        for (int a = 0; a < NX; ++a) {
            const float d = max0(max0(xr[a][0] - x, x - xr[a][1]), 0.0f);
            ex[a] = d * d;
        }
        for (int a = 0; a < NY; ++a) {
            const float d = max0(max0(yr[a][0] - y, y - yr[a][1]), 0.0f);
            ey[a] = d * d;
        }
        for (int a = 0; a < NZ; ++a) {
            const float d = max0(max0(zr[a][0] - z, z - zr[a][1]), 0.0f);
            ez[a] = d * d;
        }
        for (int a = 0; a < NX; ++a)
            for (int b = 0; b < NY; ++b)
                for (int c = 0; c < NZ; ++c) {
                    const int box = (a * NY + b) * NZ + c;
                    float* p = base + std::size_t(3 * box) * stride + cnt[box];
                    p[0] = x, p[stride] = y, p[2 * stride] = z;
                    cnt[box] += ex[a] + ey[b] + ez[c] < kFilterLimit ? 1u : 0u;
                }
    }
#endif
    for (int b = 0; b < kBoxes; ++b) count[b] = cnt[b];
}

}  // namespace

}  // namespace plume::kernels::detail::PLUME_KDE_ISA
