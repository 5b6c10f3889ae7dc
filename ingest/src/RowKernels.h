// SPDX-License-Identifier: MIT
// Private to ingest (StepAssembler): the position kernels of the read path, in one
// pass from a cache-sized chunk of file rows to the step's interleaved offsets.
//
// One pass per chunk: scan (min, max, non-finite probe) and convert together, four rows as
// three aligned vectors. Streaming (non-temporal) stores were tried for the offsets and were
// slower on the 2-core test machine at 1e6 (3.5 ms vs 3.0 ms best of 150, load 14), so they
// are ordinary stores. Same arithmetic as the scalar loops (one subtraction per value, in
// float for float input, in double then rounded for double input): bit for bit the same.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace plume::ingest::rows {

/// Rows before `out + 3 * h` is 16-byte aligned (0..3), so that four rows are three aligned
/// vectors; n when `out` is not even float-aligned.
inline std::size_t alignedHead(const float* out, std::size_t n) {
    const auto a = reinterpret_cast<std::uintptr_t>(out);
    if (a % 4 != 0) return n;
    for (std::size_t h = 0; h < 4; ++h)
        if ((a + 12 * h) % 16 == 0) return std::min(h, n);
    return n;
}

#if defined(__SSE2__)
/// Four rows of x, y, z (one vector each) interleaved and stored to 16-byte aligned `d`.
inline void storeRows4(__m128 X, __m128 Y, __m128 Z, float* d) {
    const __m128 xy01 = _mm_unpacklo_ps(X, Y);                                 // x0 y0 x1 y1
    const __m128 xy23 = _mm_unpackhi_ps(X, Y);                                 // x2 y2 x3 y3
    const __m128 z0x1 = _mm_shuffle_ps(Z, X, _MM_SHUFFLE(1, 1, 0, 0));         // z0 z0 x1 x1
    const __m128 y1z1 = _mm_shuffle_ps(Y, Z, _MM_SHUFFLE(1, 1, 1, 1));         // y1 y1 z1 z1
    const __m128 z2x3 = _mm_shuffle_ps(Z, X, _MM_SHUFFLE(3, 3, 2, 2));         // z2 z2 x3 x3
    const __m128 y3z3 = _mm_shuffle_ps(Y, Z, _MM_SHUFFLE(3, 3, 3, 3));         // y3 y3 z3 z3
    _mm_store_ps(d, _mm_shuffle_ps(xy01, z0x1, _MM_SHUFFLE(2, 0, 1, 0)));      // x0 y0 z0 x1
    _mm_store_ps(d + 4, _mm_shuffle_ps(y1z1, xy23, _MM_SHUFFLE(1, 0, 2, 0)));  // y1 z1 x2 y2
    _mm_store_ps(d + 8, _mm_shuffle_ps(z2x3, y3z3, _MM_SHUFFLE(2, 0, 2, 0)));  // z2 x3 y3 z3
}
#endif

/// dst[i] = double(p[i]) * u + double(o[i]) * v: openPMD's position + positionOffset in SI as
/// PIConGPU stores them (float32 in-cell position, int32 cell index), two values a vector.
/// The same two products and one sum as the scalar loop, each rounded once (SSE2 has no
/// fused multiply-add, and the build targets baseline x86-64), so bit for bit the same.
inline void scaleAdd(const float* p, const std::int32_t* o, double u, double v, std::size_t n,
                     double* dst) {
    std::size_t i = 0;
#if defined(__SSE2__)
    const __m128d U = _mm_set1_pd(u), V = _mm_set1_pd(v);
    for (; i + 4 <= n; i += 4) {
        const __m128 pf = _mm_loadu_ps(p + i);
        const __m128i oi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(o + i));
        const __m128d p01 = _mm_cvtps_pd(pf), p23 = _mm_cvtps_pd(_mm_movehl_ps(pf, pf));
        const __m128d o01 = _mm_cvtepi32_pd(oi);
        const __m128d o23 = _mm_cvtepi32_pd(_mm_shuffle_epi32(oi, _MM_SHUFFLE(1, 0, 3, 2)));
        _mm_storeu_pd(dst + i, _mm_add_pd(_mm_mul_pd(p01, U), _mm_mul_pd(o01, V)));
        _mm_storeu_pd(dst + i + 2, _mm_add_pd(_mm_mul_pd(p23, U), _mm_mul_pd(o23, V)));
    }
#endif
    for (; i < n; ++i) dst[i] = static_cast<double>(p[i]) * u + static_cast<double>(o[i]) * v;
}

/// Min, max and a non-finite probe per axis, in the pass that converts (see Scan::finite).
struct Scan {
    float lo[3], hi[3];
    float probe = 0;  ///< sum of v - v: 0 unless some value was NaN or infinite
    bool finite() const { return probe == 0; }
    void add(int a, float v) {
        lo[a] = std::min(lo[a], v), hi[a] = std::max(hi[a], v);
        probe += v - v;
    }
};

#if defined(__SSE2__)
/// Folds vector lanes into `s`: lane j of vector k holds axis axisOf(k, j).
template <class AxisOf>
void fold(Scan& s, const __m128* mn, const __m128* mx, const __m128* pr, int vectors,
          const AxisOf& axisOf) {
    alignas(16) float l[4], h[4], p[4];
    for (int k = 0; k < vectors; ++k) {
        _mm_store_ps(l, mn[k]), _mm_store_ps(h, mx[k]), _mm_store_ps(p, pr[k]);
        for (int j = 0; j < 4; ++j) {
            const int a = axisOf(k, j);
            s.lo[a] = std::min(s.lo[a], l[j]), s.hi[a] = std::max(s.hi[a], h[j]);
            s.probe += p[j];
        }
    }
}
#endif

/// out[3i + a] = axis_a[i] - o[a] for separate x, y, z arrays, and their Scan (of the
/// inputs). Offsets are written whatever the scan finds: a caller that finds the chunk bad
/// rewrites them.
inline Scan xyzToRows(const float* x, const float* y, const float* z, std::size_t n,
                      const float o[3], float* out) {
    Scan s{{x[0], y[0], z[0]}, {x[0], y[0], z[0]}};
    std::size_t i = 0;
    auto scalar = [&](std::size_t end) {
        for (; i < end; ++i) {
            s.add(0, x[i]), s.add(1, y[i]), s.add(2, z[i]);
            out[3 * i] = x[i] - o[0], out[3 * i + 1] = y[i] - o[1], out[3 * i + 2] = z[i] - o[2];
        }
    };
    scalar(alignedHead(out, n));
#if defined(__SSE2__)
    const __m128 ox = _mm_set1_ps(o[0]), oy = _mm_set1_ps(o[1]), oz = _mm_set1_ps(o[2]);
    __m128 mn[3] = {_mm_set1_ps(x[0]), _mm_set1_ps(y[0]), _mm_set1_ps(z[0])};
    __m128 mx[3] = {mn[0], mn[1], mn[2]};
    __m128 pr[3] = {_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps()};
    for (; i + 4 <= n; i += 4) {
        const __m128 in[3] = {_mm_loadu_ps(x + i), _mm_loadu_ps(y + i), _mm_loadu_ps(z + i)};
        for (int a = 0; a < 3; ++a) {
            mn[a] = _mm_min_ps(mn[a], in[a]), mx[a] = _mm_max_ps(mx[a], in[a]);
            pr[a] = _mm_add_ps(pr[a], _mm_sub_ps(in[a], in[a]));  // NaN for NaN and Inf
        }
        const __m128 X = _mm_sub_ps(in[0], ox);
        const __m128 Y = _mm_sub_ps(in[1], oy);
        const __m128 Z = _mm_sub_ps(in[2], oz);
        storeRows4(X, Y, Z, out + 3 * i);
    }
    fold(s, mn, mx, pr, 3, [](int k, int) { return k; });
#endif
    scalar(n);
    return s;
}

/// Scan's double twin, for double x, y, z (float64 files, openPMD's scale-add).
struct ScanD {
    double lo[3], hi[3];
    double probe = 0;  ///< sum of v - v: 0 unless some value was NaN or infinite
    bool finite() const { return probe == 0; }
    void add(int a, double v) {
        lo[a] = std::min(lo[a], v), hi[a] = std::max(hi[a], v);
        probe += v - v;
    }
};

/// out[3i + a] = float(axis_a[i] - o[a]) for separate double x, y, z arrays (the difference
/// in double, then rounded: as the scalar loop), and their ScanD, in the one pass. Offsets
/// are written whatever the scan finds, as for float.
inline ScanD xyzToRowsScan(const double* x, const double* y, const double* z, std::size_t n,
                           const double o[3], float* out) {
    ScanD s{{x[0], y[0], z[0]}, {x[0], y[0], z[0]}};
    std::size_t i = 0;
    auto scalar = [&](std::size_t end) {
        for (; i < end; ++i) {
            s.add(0, x[i]), s.add(1, y[i]), s.add(2, z[i]);
            out[3 * i] = static_cast<float>(x[i] - o[0]);
            out[3 * i + 1] = static_cast<float>(y[i] - o[1]);
            out[3 * i + 2] = static_cast<float>(z[i] - o[2]);
        }
    };
    scalar(alignedHead(out, n));
#if defined(__SSE2__)
    const double* in[3] = {x, y, z};
    __m128d mn[3], mx[3], pr[3], ov[3];
    for (int a = 0; a < 3; ++a)
        mn[a] = mx[a] = _mm_set1_pd(in[a][0]), pr[a] = _mm_setzero_pd(), ov[a] = _mm_set1_pd(o[a]);
    for (; i + 4 <= n; i += 4) {
        __m128 f[3];
        for (int a = 0; a < 3; ++a) {
            const __m128d lo = _mm_loadu_pd(in[a] + i), hi = _mm_loadu_pd(in[a] + i + 2);
            mn[a] = _mm_min_pd(mn[a], _mm_min_pd(lo, hi));
            mx[a] = _mm_max_pd(mx[a], _mm_max_pd(lo, hi));
            pr[a] = _mm_add_pd(pr[a], _mm_add_pd(_mm_sub_pd(lo, lo), _mm_sub_pd(hi, hi)));
            f[a] = _mm_movelh_ps(_mm_cvtpd_ps(_mm_sub_pd(lo, ov[a])),
                                 _mm_cvtpd_ps(_mm_sub_pd(hi, ov[a])));
        }
        storeRows4(f[0], f[1], f[2], out + 3 * i);
    }
    for (int a = 0; a < 3; ++a) {
        alignas(16) double l[2], h[2], p[2];
        _mm_store_pd(l, mn[a]), _mm_store_pd(h, mx[a]), _mm_store_pd(p, pr[a]);
        s.lo[a] = std::min({s.lo[a], l[0], l[1]}), s.hi[a] = std::max({s.hi[a], h[0], h[1]});
        s.probe += p[0] + p[1];
    }
#endif
    scalar(n);
    return s;
}

/// out[3i + a] = rows[3i + a] - o[a] for interleaved rows, and their Scan.
inline Scan rowsToRows(const float* r, std::size_t n, const float o[3], float* out) {
    Scan s{{r[0], r[1], r[2]}, {r[0], r[1], r[2]}};
    std::size_t i = 0;
    auto scalar = [&](std::size_t end) {
        for (; i < end; ++i)
            for (std::size_t a = 0; a < 3; ++a) {
                s.add(int(a), r[3 * i + a]);
                out[3 * i + a] = r[3 * i + a] - o[a];
            }
    };
    scalar(alignedHead(out, n));
#if defined(__SSE2__)
    const __m128 o0 = _mm_setr_ps(o[0], o[1], o[2], o[0]);
    const __m128 o1 = _mm_setr_ps(o[1], o[2], o[0], o[1]);
    const __m128 o2 = _mm_setr_ps(o[2], o[0], o[1], o[2]);
    // Four rows are three vectors; lane j of vector k holds axis (4k + j) % 3.
    const __m128 first = _mm_setr_ps(r[0], r[1], r[2], r[0]);
    __m128 mn[3] = {first, _mm_shuffle_ps(first, first, _MM_SHUFFLE(1, 0, 2, 1)),
                    _mm_shuffle_ps(first, first, _MM_SHUFFLE(2, 1, 0, 2))};
    __m128 mx[3] = {mn[0], mn[1], mn[2]};
    __m128 pr[3] = {_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps()};
    const __m128 o3[3] = {o0, o1, o2};
    for (; i + 4 <= n; i += 4) {
        const float* src = r + 3 * i;
        float* d = out + 3 * i;
        for (int k = 0; k < 3; ++k) {
            const __m128 v = _mm_loadu_ps(src + 4 * k);
            mn[k] = _mm_min_ps(mn[k], v), mx[k] = _mm_max_ps(mx[k], v);
            pr[k] = _mm_add_ps(pr[k], _mm_sub_ps(v, v));
            _mm_store_ps(d + 4 * k, _mm_sub_ps(v, o3[k]));
        }
    }
    fold(s, mn, mx, pr, 3, [](int k, int j) { return (4 * k + j) % 3; });
#endif
    scalar(n);
    return s;
}

}  // namespace plume::ingest::rows
