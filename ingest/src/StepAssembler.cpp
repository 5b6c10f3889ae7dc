// SPDX-License-Identifier: MIT
#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <type_traits>

#include <glm/common.hpp>

#include "Readers.h"
#include "RowKernels.h"
#include "plume/ingest/Error.h"
#include "plume/ingest/Reader.h"

namespace plume::ingest {

namespace {

// Resizes `v` to n; when it must grow, to fresh memory marked for transparent huge pages
// first (THP is "madvise" on Debian-like systems): a step's buffers are tens to hundreds of
// MiB, and a 4 KiB page fault costs ~45 us on the test VM (bench_read, fresh buffers: 2.7 s
// for the 240 MB of a 1e7 step, raw HDF5 as much), 512 times fewer with 2 MiB pages.
template <class T>
void resizeHuge(std::vector<T>& v, std::size_t n) {
    constexpr std::size_t kHuge = std::size_t(2) << 20;
    // Only above glibc's largest mmap threshold (32 MiB), where every such buffer is a fresh
    // mapping; below, malloc may hand back the buffer a freed step left, with no faults at all
    // (marking those made a fresh 1e6 read 5x slower: 62 vs 12 ms). 2 MiB more capacity
    // (address space, never touched) puts the buffer's last 2 MiB boundary inside it; the part
    // before its first boundary (malloc does not align) keeps 4 KiB pages.
    if (v.capacity() < n && n * sizeof(T) > (std::size_t(32) << 20)) {
        std::vector<T> fresh;
        fresh.reserve(n + kHuge / sizeof(T));
        const auto begin = reinterpret_cast<std::uintptr_t>(fresh.data());
        const std::uintptr_t lo = (begin + kHuge - 1) / kHuge * kHuge;
        const std::uintptr_t hi = (begin + fresh.capacity() * sizeof(T)) / kHuge * kHuge;
        if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // a hint
        fresh.assign(v.begin(), v.end());
        v.swap(fresh);
    }
    v.resize(n);
}

}  // namespace

struct StepAssembler::Impl {
    ParticleStep step;
    std::size_t declared = 0;
    std::size_t seen = 0;
    bool originSet = false;
    std::vector<std::size_t> dropped;  // row indices, ascending
    std::string context;
    std::size_t written = 0;  // floats of offsets filled so far
    std::vector<std::int64_t> spareIds;
    std::vector<AttributeData> spareAttributes;
    StepChunkSink sink;        // streaming mode: chunks go here, not into step.offsets
    std::size_t streamed = 0;  // positions handed to the sink

    // Rows [first, first + n): axis a of row i at a[i * S] (x, y) and z[i * SZ]; S = 1 for
    // separate arrays, S = 3 for interleaved rows, SZ = 0 for 2-D rows (z points at a zero).
    template <class T, std::size_t S, std::size_t SZ>
    void positions(std::size_t first, const T* x, const T* y, const T* z, std::size_t n);

    template <class T>
    void rowPositions(std::size_t first, const T* rows, std::size_t dim, std::size_t n) {
        static constexpr T kZero = 0;
        if (dim == 3)
            positions<T, 3, 3>(first, rows, rows + 1, rows + 2, n);
        else if (dim == 2)
            positions<T, 2, 0>(first, rows, rows + 1, &kZero, n);
        else
            throw IngestError(context, "", step.index,
                              "internal: position rows of " + std::to_string(dim) + " values");
    }

    // The first DroppedRows::kKept dropped rows' values of one attribute (before compacting).
    void keepDropped(std::vector<std::int64_t>* rowIds, const std::string* name, int width,
                     const std::vector<float>* rowValues) {
        const std::size_t kept = std::min(dropped.size(), DroppedRows::kKept);
        if (kept == 0) return;
        if (rowIds) {
            step.dropped.ids.resize(kept);
            for (std::size_t d = 0; d < kept; ++d) step.dropped.ids[d] = (*rowIds)[dropped[d]];
            return;
        }
        AttributeData a{*name, width, std::vector<float>(kept * std::size_t(width))};
        for (std::size_t d = 0; d < kept; ++d)
            for (int c = 0; c < width; ++c)
                a.values[d * std::size_t(width) + std::size_t(c)] =
                    (*rowValues)[dropped[d] * std::size_t(width) + std::size_t(c)];
        step.dropped.attributes.push_back(std::move(a));
    }

    template <class T>
    std::vector<T> compact(std::vector<T> rows, std::size_t width) const {
        if (dropped.empty()) return rows;
        std::size_t out = 0, d = 0;
        for (std::size_t r = 0; r < declared; ++r) {
            if (d < dropped.size() && dropped[d] == r) {
                ++d;
                continue;
            }
            for (std::size_t c = 0; c < width; ++c) rows[out * width + c] = rows[r * width + c];
            ++out;
        }
        rows.resize(out * width);
        return rows;
    }
};

StepAssembler::StepAssembler(std::size_t index, double time, std::size_t count, std::string context,
                             ParticleStep recycle)
    : mImpl(std::make_unique<Impl>()) {
    mImpl->spareIds = std::move(recycle.ids);
    mImpl->spareAttributes = std::move(recycle.attributes);
    mImpl->step.offsets = std::move(recycle.offsets);
    resizeHuge(mImpl->step.offsets, 3 * count);  // no-op (no zeroing) when recycled at this size
    mImpl->step.index = index;
    mImpl->step.time = time;
    mImpl->declared = count;
    mImpl->context = std::move(context);
}

StepAssembler::StepAssembler(std::size_t index, double time, std::size_t count, std::string context,
                             StepChunkSink sink)
    : mImpl(std::make_unique<Impl>()) {
    mImpl->step.index = index;
    mImpl->step.time = time;
    mImpl->declared = count;
    mImpl->context = std::move(context);
    mImpl->sink = std::move(sink);
}

StepAssembler::~StepAssembler() = default;

std::size_t StepAssembler::rowsSeen() const noexcept {
    return mImpl->seen;
}

std::size_t StepAssembler::keptRows() const noexcept {
    return mImpl->sink ? mImpl->streamed : mImpl->written / 3;
}

template <class T, std::size_t S, std::size_t SZ>
void StepAssembler::Impl::positions(std::size_t first, const T* x, const T* y, const T* z,
                                    std::size_t n) {
    if (first != seen || first + n > declared)
        throw IngestError(context, "", step.index,
                          "internal: position rows out of order or beyond the declared count");
    if (n == 0) return;
    if (!originSet) {
        // Origin: the per-axis median of (a sample of) this first chunk's finite positions.
        // Float offsets are then accurate relative to the bulk of the cloud wherever it
        // sits, and one runaway particle far away cannot ruin the precision of the rest
        // (a bounds centre would put the origin halfway to it).
        std::vector<double> sx, sy, sz;
        const std::size_t stride = std::max<std::size_t>(1, n / 4096);
        for (std::size_t i = 0; i < n; i += stride)
            if (std::isfinite(x[i * S]) && std::isfinite(y[i * S]) && std::isfinite(z[i * SZ]))
                sx.push_back(x[i * S]), sy.push_back(y[i * S]), sz.push_back(z[i * SZ]);
        if (!sx.empty()) {
            auto median = [](std::vector<double>& v) {
                const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
                std::nth_element(v.begin(), mid, v.end());
                return *mid;
            };
            step.origin = glm::dvec3(median(sx), median(sy), median(sz));
            originSet = true;
        }
    }
    const double ox = step.origin.x, oy = step.origin.y, oz = step.origin.z;
    if (sink && step.offsets.size() < 3 * n) step.offsets.resize(3 * n);  // one chunk's buffer
    float* off = step.offsets.data() + written;
    // Fast path in two vectorisable passes: bounds plus a non-finite detector (x - x is NaN
    // exactly for NaN and Inf), then the conversion. For float input the origin (a median
    // of the input) is itself a float, and the float difference x - o is the correctly
    // rounded exact difference: the same value as rounding the double difference.
    // Float32 x, y, z arrays or xyz rows, double x, y, z: one fused pass converts and scans
    // (RowKernels.h); other inputs (double rows, 2-D rows) scan first, then convert.
    constexpr bool kFloatRows = std::is_same_v<T, float> && S == 3 && SZ == 3;
    constexpr bool kFloatXyz = std::is_same_v<T, float> && S == 1 && SZ == 1;
    constexpr bool kDoubleXyz = std::is_same_v<T, double> && S == 1 && SZ == 1;
    T lx = x[0], ly = y[0], lz = z[0], hx = x[0], hy = y[0], hz = z[0], nanProbe = 0;
    if constexpr (kDoubleXyz) {  // double x, y, z (openPMD's scale-add, float64 files): fused too
        const double o3[3] = {ox, oy, oz};
        const rows::ScanD sc = rows::xyzToRowsScan(x, y, z, n, o3, off);
        nanProbe = sc.finite() ? 0.0 : 1.0;
        lx = sc.lo[0], ly = sc.lo[1], lz = sc.lo[2], hx = sc.hi[0], hy = sc.hi[1], hz = sc.hi[2];
    } else if constexpr (kFloatRows || kFloatXyz) {
        const float o3[3] = {float(ox), float(oy), float(oz)};
        const rows::Scan sc =
            kFloatRows ? rows::rowsToRows(x, n, o3, off) : rows::xyzToRows(x, y, z, n, o3, off);
        nanProbe = sc.finite() ? 0.0f : 1.0f;
        lx = sc.lo[0], ly = sc.lo[1], lz = sc.lo[2], hx = sc.hi[0], hy = sc.hi[1], hz = sc.hi[2];
    } else {
#pragma omp simd reduction(min : lx, ly, lz) reduction(max : hx, hy, hz) reduction(+ : nanProbe)
        for (std::size_t i = 0; i < n; ++i) {
            lx = x[i * S] < lx ? x[i * S] : lx, ly = y[i * S] < ly ? y[i * S] : ly;
            lz = z[i * SZ] < lz ? z[i * SZ] : lz;
            hx = x[i * S] > hx ? x[i * S] : hx, hy = y[i * S] > hy ? y[i * S] : hy;
            hz = z[i * SZ] > hz ? z[i * SZ] : hz;
            nanProbe += (x[i * S] - x[i * S]) + (y[i * S] - y[i * S]) + (z[i * SZ] - z[i * SZ]);
        }
    }
    // Offsets beyond float range (finite inputs 1e38 apart) also need the slow path.
    constexpr double kFloatMax = 3.0e38;
    const bool bad =
        !(nanProbe == 0 && double(hx) - ox < kFloatMax && ox - double(lx) < kFloatMax &&
          double(hy) - oy < kFloatMax && oy - double(ly) < kFloatMax &&
          double(hz) - oz < kFloatMax && oz - double(lz) < kFloatMax);
    if constexpr (!kFloatRows && !kFloatXyz && !kDoubleXyz) {
        if (!bad) {
            const T tox = static_cast<T>(ox), toy = static_cast<T>(oy), toz = static_cast<T>(oz);
#pragma omp simd
            for (std::size_t i = 0; i < n; ++i) {
                off[3 * i] = static_cast<float>(x[i * S] - tox);
                off[3 * i + 1] = static_cast<float>(y[i * S] - toy);
                off[3 * i + 2] = static_cast<float>(z[i * SZ] - toz);
            }
        }
    }
    glm::dvec3 lo = step.bounds.lo, hi = step.bounds.hi;
    if (!bad) {
        lo = glm::min(lo, glm::dvec3(lx, ly, lz));
        hi = glm::max(hi, glm::dvec3(hx, hy, hz));
    }
    if (bad) {  // rare: redo this chunk, dropping the rows that cannot be represented
        lo = step.bounds.lo, hi = step.bounds.hi;
        std::size_t k = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const double px = double(x[i * S]), py = double(y[i * S]), pz = double(z[i * SZ]);
            const float fx = static_cast<float>(px - ox), fy = static_cast<float>(py - oy),
                        fz = static_cast<float>(pz - oz);
            if (!(std::isfinite(fx) && std::isfinite(fy) && std::isfinite(fz))) {
                if (dropped.size() < DroppedRows::kKept)
                    step.dropped.positions.insert(step.dropped.positions.end(), {px, py, pz});
                dropped.push_back(first + i);
                continue;
            }
            off[k] = fx, off[k + 1] = fy, off[k + 2] = fz;
            k += 3;
            lo = glm::dvec3(std::min(lo.x, px), std::min(lo.y, py), std::min(lo.z, pz));
            hi = glm::dvec3(std::max(hi.x, px), std::max(hi.y, py), std::max(hi.z, pz));
        }
        written += k;
    } else {
        written += 3 * n;
    }
    step.bounds.lo = lo, step.bounds.hi = hi;
    seen += n;
    if (sink) {
        sink(step.origin, std::span<const float>(step.offsets.data(), written));
        streamed += written / 3;
        written = 0;
    }
}

void StepAssembler::positions(std::size_t first, const double* x, const double* y, const double* z,
                              std::size_t n) {
    mImpl->positions<double, 1, 1>(first, x, y, z, n);
}

void StepAssembler::positions(std::size_t first, const float* x, const float* y, const float* z,
                              std::size_t n) {
    mImpl->positions<float, 1, 1>(first, x, y, z, n);
}

void StepAssembler::positionRows(std::size_t first, const double* rows, std::size_t dim,
                                 std::size_t n) {
    mImpl->rowPositions(first, rows, dim, n);
}

void StepAssembler::positionRows(std::size_t first, const float* rows, std::size_t dim,
                                 std::size_t n) {
    mImpl->rowPositions(first, rows, dim, n);
}

std::vector<std::int64_t> StepAssembler::idBuffer() {
    std::vector<std::int64_t> buf = std::move(mImpl->spareIds);
    resizeHuge(buf, mImpl->declared);
    return buf;
}

std::vector<float> StepAssembler::attributeBuffer(const std::string& name, int components) {
    // Prefer the buffer this attribute had last time (same size), else any spare one.
    auto& spare = mImpl->spareAttributes;
    std::vector<float> buf;
    if (!spare.empty()) {
        auto it = std::find_if(spare.begin(), spare.end(),
                               [&](const AttributeData& a) { return a.name == name; });
        if (it == spare.end()) it = spare.end() - 1;
        buf = std::move(it->values);
        spare.erase(it);
    }
    resizeHuge(buf, mImpl->declared * static_cast<std::size_t>(std::max(components, 1)));
    return buf;
}

// Cloned for AVX-512F (64-bit min/max in one instruction) and AVX2 (64-bit vector compares),
// chosen at load time; baseline x86-64 otherwise.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
StepAssembler::IdOrder
idOrder(const std::int64_t* v, std::size_t n) {
    StepAssembler::IdOrder o;
    if (n == 0) return o;
    std::int64_t lo = v[0], hi = v[0];
    std::size_t up = 0, down = 0;
#pragma omp simd reduction(min : lo) reduction(max : hi) reduction(+ : up, down)
    for (std::size_t i = 1; i < n; ++i) {
        lo = v[i] < lo ? v[i] : lo;
        hi = v[i] > hi ? v[i] : hi;
        up += v[i] > v[i - 1];
        down += v[i] < v[i - 1];
    }
    o.lo = lo, o.hi = hi;
    o.increasing = up == n - 1, o.decreasing = down == n - 1;
    return o;
}

void joinIdOrder(StepAssembler::IdOrder& all, const StepAssembler::IdOrder& next,
                 std::int64_t lastBefore, std::int64_t firstOfNext, bool first) {
    if (first) {
        all = next;
        return;
    }
    all.increasing = all.increasing && next.increasing && firstOfNext > lastBefore;
    all.decreasing = all.decreasing && next.decreasing && firstOfNext < lastBefore;
    all.lo = std::min(all.lo, next.lo), all.hi = std::max(all.hi, next.hi);
}

namespace {

// Rows whose id equals an earlier row's. Linear for the common files: ids strictly
// increasing or decreasing (one vectorised pass: as writers store them, or reversed), or
// within a range at most 8x the count (a bitmap of range/8 bytes); otherwise a sorted copy
// (8 bytes per id, n log n).
std::size_t countDuplicates(const std::vector<std::int64_t>& ids,
                            const StepAssembler::IdOrder* known) {
    const std::size_t n = ids.size();
    if (n < 2) return 0;
    const StepAssembler::IdOrder order = known ? *known : idOrder(ids.data(), n);
    if (order.increasing || order.decreasing) return 0;
    const std::int64_t lo = order.lo, hi = order.hi;
    const auto range = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo);
    std::size_t repeated = 0;
    if (range / 8 <= n) {
        std::vector<std::uint64_t> seen(static_cast<std::size_t>(range / 64) + 1, 0);
        for (std::int64_t id : ids) {
            const auto bit = static_cast<std::uint64_t>(id) - static_cast<std::uint64_t>(lo);
            std::uint64_t& word = seen[static_cast<std::size_t>(bit / 64)];
            const std::uint64_t mask = std::uint64_t(1) << (bit % 64);
            repeated += (word & mask) != 0;
            word |= mask;
        }
        return repeated;
    }
    std::vector<std::int64_t> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t i = 1; i < n; ++i) repeated += sorted[i] == sorted[i - 1];
    return repeated;
}

}  // namespace

void StepAssembler::ids(std::vector<std::int64_t> rowIds, std::size_t nonFinite,
                        const IdOrder* order) {
    Impl& m = *mImpl;
    if (rowIds.size() != m.declared)
        throw IngestError(m.context, "", m.step.index,
                          std::to_string(rowIds.size()) + " ids for " + std::to_string(m.declared) +
                              " particles");
    m.keepDropped(&rowIds, nullptr, 1, nullptr);
    m.step.ids = m.compact(std::move(rowIds), 1);
    m.step.idsFromFile = true;
    m.step.nonFiniteIds = nonFinite;
    // The order noted at read describes the rows; after dropping rows it no longer does.
    m.step.duplicateIds = countDuplicates(m.step.ids, m.dropped.empty() ? order : nullptr);
    const std::string at = m.context + " (step " + std::to_string(m.step.index) + "): ";
    if (nonFinite > 0)
        m.step.warnings.push_back(at + std::to_string(nonFinite) + " of " +
                                  std::to_string(m.declared) +
                                  " particle ids are NaN or infinite (a float id dataset): they "
                                  "cannot name particles");
    if (m.step.duplicateIds > 0)
        m.step.warnings.push_back(at + std::to_string(m.step.duplicateIds) + " of " +
                                  std::to_string(m.step.ids.size()) +
                                  " particles repeat an id of this step: ids do not identify "
                                  "particles here (trajectories refuse this step)");
}

void StepAssembler::attribute(std::string name, int components, std::vector<float> rowValues) {
    Impl& m = *mImpl;
    if (components < 1 || rowValues.size() != m.declared * static_cast<std::size_t>(components))
        throw IngestError(m.context, name, m.step.index,
                          std::to_string(rowValues.size()) + " values for " +
                              std::to_string(m.declared) + " particles");
    m.keepDropped(nullptr, &name, components, &rowValues);
    m.step.attributes.push_back(
        {std::move(name), components,
         m.compact(std::move(rowValues), static_cast<std::size_t>(components))});
}

void StepAssembler::warn(std::string message) {
    mImpl->step.warnings.push_back(std::move(message));
}

ParticleStep StepAssembler::finish() {
    Impl& m = *mImpl;
    if (m.seen != m.declared)
        throw IngestError(m.context, "", m.step.index,
                          "only " + std::to_string(m.seen) + " of " + std::to_string(m.declared) +
                              " positions were read");
    if (m.sink && (m.step.idsFromFile || !m.step.attributes.empty()))
        throw IngestError(m.context, "", m.step.index,
                          "internal: ids or attributes read into a streamed step");
    if (!m.step.idsFromFile && !m.sink) {
        const std::size_t kept = std::min(m.dropped.size(), DroppedRows::kKept);
        m.step.dropped.ids.assign(m.dropped.begin(), m.dropped.begin() + std::ptrdiff_t(kept));
        m.step.ids = std::move(m.spareIds);
        resizeHuge(m.step.ids, m.declared - m.dropped.size());
        std::size_t d = 0, k = 0;
        for (std::size_t r = 0; r < m.declared; ++r) {
            if (d < m.dropped.size() && m.dropped[d] == r) {
                ++d;
                continue;
            }
            m.step.ids[k++] = static_cast<std::int64_t>(r);
        }
    }
    m.step.offsets.resize(m.sink ? 0 : m.written);
    if (m.sink) m.step.offsets.shrink_to_fit();
    m.step.droppedNonFinite = m.dropped.size();
    if (!m.dropped.empty())
        m.step.warnings.push_back(m.context + " (step " + std::to_string(m.step.index) +
                                  "): " + std::to_string(m.dropped.size()) +
                                  " particles with a NaN/Inf position dropped");
    return std::move(m.step);
}

}  // namespace plume::ingest
