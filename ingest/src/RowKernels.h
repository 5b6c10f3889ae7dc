// SPDX-License-Identifier: MIT
// Private to ingest (StepAssembler): the float32 position kernels of the read path, in one
// pass from a cache-sized chunk of file rows to the step's interleaved offsets.
//
// The offsets are written with streaming (non-temporal) stores: a step's offsets are far
// larger than the cache and are not read again during the read, so ordinary stores would
// first fetch every destination line from memory (read-for-ownership), doubling the memory
// traffic of the conversion; the raw HDF5 read the readers are measured against copies with
// the kernel's streaming copy. Same arithmetic as the scalar loops (one float subtraction per
// value), so the results are bit for bit the same.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace plume::ingest::rows {

/// Per-axis min and max of n interleaved xyz rows, and whether all of them are finite.
inline bool scanXyz(const float* r, std::size_t n, float lo[3], float hi[3]) {
    float probe = 0;
    std::size_t i = 0;
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = r[a];
#if defined(__SSE2__)
    if (n >= 4) {
    // Four rows are three vectors; lane j of vector k holds axis (4k + j) % 3.
    __m128 mn[3], mx[3], pr = _mm_setzero_ps();
    for (int k = 0; k < 3; ++k) mn[k] = mx[k] = _mm_loadu_ps(r + 4 * k);
    for (; i + 4 <= n; i += 4) {
        for (int k = 0; k < 3; ++k) {
            const __m128 v = _mm_loadu_ps(r + 3 * i + 4 * std::size_t(k));
            mn[k] = _mm_min_ps(mn[k], v), mx[k] = _mm_max_ps(mx[k], v);
            pr = _mm_add_ps(pr, _mm_sub_ps(v, v));  // NaN for NaN and Inf
        }
    }
    alignas(16) float l[12], h[12], p[4];
    for (int k = 0; k < 3; ++k) _mm_store_ps(l + 4 * k, mn[k]), _mm_store_ps(h + 4 * k, mx[k]);
    _mm_store_ps(p, pr);
    for (int j = 0; j < 12; ++j) lo[j % 3] = std::min(lo[j % 3], l[j]), hi[j % 3] = std::max(hi[j % 3], h[j]);
    probe = (p[0] + p[1]) + (p[2] + p[3]);
    }
#endif
    for (; i < n; ++i)
        for (int a = 0; a < 3; ++a) {
            const float v = r[3 * i + std::size_t(a)];
            lo[a] = std::min(lo[a], v), hi[a] = std::max(hi[a], v);
            probe += v - v;
        }
    return probe == 0;
}

/// Rows before `out + 3 * h` is 16-byte aligned (0..3), so that four rows are three aligned
/// vectors; n when `out` is not even float-aligned.
inline std::size_t alignedHead(const float* out, std::size_t n) {
    const auto a = reinterpret_cast<std::uintptr_t>(out);
    if (a % 4 != 0) return n;
    for (std::size_t h = 0; h < 4; ++h)
        if ((a + 12 * h) % 16 == 0) return std::min(h, n);
    return n;
}

/// out[3i + a] = axis_a[i] - o[a] for separate x, y, z arrays.
inline void xyzToRows(const float* x, const float* y, const float* z, std::size_t n,
                      const float o[3], float* out) {
    std::size_t i = 0;
    auto scalar = [&](std::size_t end) {
        for (; i < end; ++i)
            out[3 * i] = x[i] - o[0], out[3 * i + 1] = y[i] - o[1], out[3 * i + 2] = z[i] - o[2];
    };
    scalar(alignedHead(out, n));
#if defined(__SSE2__)
    const __m128 ox = _mm_set1_ps(o[0]), oy = _mm_set1_ps(o[1]), oz = _mm_set1_ps(o[2]);
    for (; i + 4 <= n; i += 4) {
        const __m128 X = _mm_sub_ps(_mm_loadu_ps(x + i), ox);
        const __m128 Y = _mm_sub_ps(_mm_loadu_ps(y + i), oy);
        const __m128 Z = _mm_sub_ps(_mm_loadu_ps(z + i), oz);
        const __m128 xy01 = _mm_unpacklo_ps(X, Y);                          // x0 y0 x1 y1
        const __m128 xy23 = _mm_unpackhi_ps(X, Y);                          // x2 y2 x3 y3
        const __m128 z0x1 = _mm_shuffle_ps(Z, X, _MM_SHUFFLE(1, 1, 0, 0));  // z0 z0 x1 x1
        const __m128 y1z1 = _mm_shuffle_ps(Y, Z, _MM_SHUFFLE(1, 1, 1, 1));  // y1 y1 z1 z1
        const __m128 z2x3 = _mm_shuffle_ps(Z, X, _MM_SHUFFLE(3, 3, 2, 2));  // z2 z2 x3 x3
        const __m128 y3z3 = _mm_shuffle_ps(Y, Z, _MM_SHUFFLE(3, 3, 3, 3));  // y3 y3 z3 z3
        float* d = out + 3 * i;
        _mm_stream_ps(d, _mm_shuffle_ps(xy01, z0x1, _MM_SHUFFLE(2, 0, 1, 0)));      // x0 y0 z0 x1
        _mm_stream_ps(d + 4, _mm_shuffle_ps(y1z1, xy23, _MM_SHUFFLE(1, 0, 2, 0)));  // y1 z1 x2 y2
        _mm_stream_ps(d + 8, _mm_shuffle_ps(z2x3, y3z3, _MM_SHUFFLE(2, 0, 2, 0)));  // z2 x3 y3 z3
    }
    _mm_sfence();
#endif
    scalar(n);
}

/// out[3i + a] = rows[3i + a] - o[a] for interleaved rows.
inline void rowsToRows(const float* r, std::size_t n, const float o[3], float* out) {
    std::size_t i = 0;
    auto scalar = [&](std::size_t end) {
        for (; i < end; ++i)
            for (std::size_t a = 0; a < 3; ++a) out[3 * i + a] = r[3 * i + a] - o[a];
    };
    scalar(alignedHead(out, n));
#if defined(__SSE2__)
    const __m128 o0 = _mm_setr_ps(o[0], o[1], o[2], o[0]);
    const __m128 o1 = _mm_setr_ps(o[1], o[2], o[0], o[1]);
    const __m128 o2 = _mm_setr_ps(o[2], o[0], o[1], o[2]);
    for (; i + 4 <= n; i += 4) {
        const float* s = r + 3 * i;
        float* d = out + 3 * i;
        _mm_stream_ps(d, _mm_sub_ps(_mm_loadu_ps(s), o0));
        _mm_stream_ps(d + 4, _mm_sub_ps(_mm_loadu_ps(s + 4), o1));
        _mm_stream_ps(d + 8, _mm_sub_ps(_mm_loadu_ps(s + 8), o2));
    }
    _mm_sfence();
#endif
    scalar(n);
}

}  // namespace plume::ingest::rows
