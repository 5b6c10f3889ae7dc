// SPDX-License-Identifier: MIT
// One block of the CPU bake, as a gather: the block's 512 voxels are 32 tiles of 2 x 2 x 4
// voxels, one 16-lane vector each (two AVX2 or four SSE vectors). Each tile sums, in registers,
// the particles of its own list: those within r of the tile's box, found by filtering the
// block's list (within r of the block) per 4^3 sub-block, then per tile. A 2x2x4 box keeps
// ~66 % of its evaluated pairs in reach at r = 8 voxels, ~46 % at 4. Coordinates are scaled by
// 1 / R so q = 1 - |e|^2 is three FMAs. Float sums are flushed into double every kFlush
// particles: the rounding bound (kFlush - 1) * 2^-24 of a positive sum stays below 1e-5.
//
// Included once per instruction set with PLUME_KDE_ISA naming the namespace; uses nothing
// from the standard library that could be instantiated here (see KdeBlockKernel.h).
#include <immintrin.h>

#include <cstdint>

#include "KdeBlockKernel.h"

#ifndef PLUME_KDE_ISA
#error "define PLUME_KDE_ISA (the namespace of this instruction set's kernel)"
#endif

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

constexpr int kLanes = 16;                // voxels per tile: 2 (x) * 2 (y) * 4 (z)
constexpr std::uint32_t kFlush = 128;     // terms per float sum before it is added into double
constexpr float kFar = 1e4f;              // padding point: q = 1 - |e|^2 < 0, a term of exactly 0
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

namespace {

// Block of one coordinate: floor by hand after the range test (branch-free, so the loops below
// vectorise with -fno-trapping-math), in double as the voxel index is.
constexpr std::int32_t kBlockBias = 1 << 20;
constexpr double kBlockLimit = double(kBlockBias - 2);

inline std::int32_t blockOf(float p, double invH, int& ok) {
    const double v = double(p) * invH * 0.125;
    const bool in = __builtin_fabs(v) < kBlockLimit + 1;  // false for NaN
    const double w = in ? v : 0.0;
    std::int32_t f = std::int32_t(w);
    f -= double(f) > w;
    ok &= int(in) & int(f > 2 - kBlockBias) & int(f < kBlockBias - 2);
    return f;
}

}  // namespace

KdeBounds boundParticles(const float* __restrict xyz, std::size_t n, double invH) {
    std::int32_t lo0 = kBlockBias, lo1 = kBlockBias, lo2 = kBlockBias, hi0 = -kBlockBias, hi1 = -kBlockBias,
                 hi2 = -kBlockBias;
    std::uint64_t skipped = 0;
    for (std::size_t i = 0; i < n; ++i) {
        int ok = 1;
        const std::int32_t f0 = blockOf(xyz[3 * i], invH, ok), f1 = blockOf(xyz[3 * i + 1], invH, ok),
                           f2 = blockOf(xyz[3 * i + 2], invH, ok);
        skipped += std::uint64_t(1 - ok);
        // Selects by mask: GCC 12 does not vectorise this loop with ?: here.
        const std::int32_t m = -ok, lo = kBlockBias & ~m, hi = -kBlockBias & ~m;
        const std::int32_t l0 = (f0 & m) | lo, l1 = (f1 & m) | lo, l2 = (f2 & m) | lo;
        const std::int32_t h0 = (f0 & m) | hi, h1 = (f1 & m) | hi, h2 = (f2 & m) | hi;
        lo0 = l0 < lo0 ? l0 : lo0, hi0 = h0 > hi0 ? h0 : hi0;
        lo1 = l1 < lo1 ? l1 : lo1, hi1 = h1 > hi1 ? h1 : hi1;
        lo2 = l2 < lo2 ? l2 : lo2, hi2 = h2 > hi2 ? h2 : hi2;
    }
    return {{lo0, lo1, lo2}, {hi0, hi1, hi2}, skipped};
}

void placeParticles(const float* __restrict xyz, std::size_t n, double invH, const std::int64_t* lo,
                    const std::int64_t* dims, std::uint64_t* __restrict index, float* __restrict lx,
                    float* __restrict ly, float* __restrict lz) {
    const std::int64_t lo0 = lo[0], lo1 = lo[1], lo2 = lo[2], d1 = dims[1], d2 = dims[2];
    for (std::size_t i = 0; i < n; ++i) {
        int ok = 1;
        const std::int32_t f0 = blockOf(xyz[3 * i], invH, ok), f1 = blockOf(xyz[3 * i + 1], invH, ok),
                           f2 = blockOf(xyz[3 * i + 2], invH, ok);
        const std::uint64_t c = std::uint64_t(((f0 - lo0) * d1 + (f1 - lo1)) * d2 + (f2 - lo2));
        index[i] = c | (std::uint64_t(0) - std::uint64_t(1 - ok));  // ~0 when not placed
    }
    if (lx)
        for (std::size_t i = 0; i < n; ++i) {
            int ok = 1;
            const std::int32_t f0 = blockOf(xyz[3 * i], invH, ok), f1 = blockOf(xyz[3 * i + 1], invH, ok),
                               f2 = blockOf(xyz[3 * i + 2], invH, ok);
            lx[i] = float(double(xyz[3 * i]) * invH - 8.0 * double(f0));
            ly[i] = float(double(xyz[3 * i + 1]) * invH - 8.0 * double(f1));
            lz[i] = float(double(xyz[3 * i + 2]) * invH - 8.0 * double(f2));
        }
}

KdeBlockStats bakeBlock(const KdeCell* cells, std::uint32_t cellCount, const KdeKernelParams& params, float* scratch,
                        std::uint32_t capacity, float* density, float* gradient) {
    const float s = params.scale;
    List block{scratch, scratch + capacity, scratch + 2 * std::size_t(capacity), 0};
    List sub{scratch + 3 * std::size_t(capacity), scratch + 4 * std::size_t(capacity), scratch + 5 * std::size_t(capacity), 0};
    float* const tileBase = scratch + 6 * std::size_t(capacity);
    {
        const float lo[3] = {0, 0, 0}, hi[3] = {7 * s, 7 * s, 7 * s};
        for (std::uint32_t c = 0; c < cellCount; ++c)
            filter<true>(cells[c].x, cells[c].y, cells[c].z, cells[c].count, cells[c].offset, s, lo, hi, block);
    }
    KdeBlockStats stats;
    for (int b = 0; b < 8; ++b) {
        const int sx = (b >> 2) * 4, sy = ((b >> 1) & 1) * 4, sz = (b & 1) * 4;
        sub.n = 0;
        const float slo[3] = {float(sx) * s, float(sy) * s, float(sz) * s};
        const float shi[3] = {float(sx + 3) * s, float(sy + 3) * s, float(sz + 3) * s};
        filter<false>(block.x, block.y, block.z, block.n, nullptr, 1, slo, shi, sub);
        // The sub-block's four 2 x 2 x 4 tiles: x0 in {sx, sx + 2}, y0 in {sy, sy + 2}.
        const ListSet tiles{tileBase, (sub.n + 47) / 16 * 16};
        std::uint32_t tileCount[4] = {0, 0, 0, 0};
        if (sub.n) {
            const float xr[2][2] = {{float(sx) * s, float(sx + 1) * s}, {float(sx + 2) * s, float(sx + 3) * s}};
            const float yr[2][2] = {{float(sy) * s, float(sy + 1) * s}, {float(sy + 2) * s, float(sy + 3) * s}};
            const float zr[1][2] = {{float(sz) * s, float(sz + 3) * s}};
            split<2, 2, 1>(sub, xr, yr, zr, tiles, tileCount);
        }
        for (int t = 0; t < 4; ++t) {
            const int x0 = sx + 2 * (t >> 1), y0 = sy + 2 * (t & 1), z0 = sz;
            List tile = tiles[t];
            tile.n = tileCount[t];
            TileSums sums = {};
            if (tile.n) {
                // Pad to whole vectors with points far outside (their terms are exactly 0), and one
                // vector more for the accumulation's look-ahead.
                const std::uint32_t padded = (tile.n + 15) / 16 * 16;
                for (std::uint32_t j = tile.n; j < padded + 16; ++j) tile.x[j] = tile.y[j] = tile.z[j] = kFar;
                tile.n = padded;
                if (params.gradient)
                    accumulate<true>(tile, x0, y0, z0, s, sums);
                else
                    accumulate<false>(tile, x0, y0, z0, s, sums);
                stats.lanes += std::uint64_t(kLanes) * tile.n;
            }
            for (int l = 0; l < kLanes; ++l) {
                const int v = ((x0 + (l >> 3)) << 6) | ((y0 + ((l >> 2) & 1)) << 3) | (z0 + (l & 3));
                const double rho = sums.rho[l];
                density[v] = float(rho);
                if (rho > 0) {
                    ++stats.active;
                    if (rho > stats.maxDensity) stats.maxDensity = rho;
                }
                if (params.gradient)
                    for (int c = 0; c < 3; ++c) gradient[3 * v + c] = float(params.gradScale * sums.g[c][l]);
            }
        }
    }
    return stats;
}

}  // namespace plume::kernels::detail::PLUME_KDE_ISA
