// SPDX-License-Identifier: MIT
#include "plume/ingest/Extent.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/vec3.hpp>

#include "plume/ingest/ParticleStep.h"

namespace plume::ingest {

namespace {

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

// The q-quantile of `v` (sorted in place around it): the element at round(q (n - 1)), so 200
// samples give the second smallest and the second largest, never an extreme.
double quantile(std::vector<double>& v, double q) {
    const auto at = static_cast<std::ptrdiff_t>(std::llround(q * double(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + at, v.end());
    return v[std::size_t(at)];
}

}  // namespace

double Extent::reach() const noexcept {
    if (outliers == 0 || box.empty() || full.empty()) return 0.0;
    double r = 0;
    for (int a = 0; a < 3; ++a) r = std::max({r, box.lo[a] - full.lo[a], full.hi[a] - box.hi[a]});
    return r;
}

std::string Extent::warning(const std::string& what) const {
    if (outliers == 0) return "";
    std::string ids;
    for (std::size_t i = 0; i < outlierIds.size(); ++i)
        ids += (i ? ", " : "") + std::to_string(outlierIds[i]);
    if (outliers > outlierIds.size()) ids += ", ...";
    const bool one = outliers == 1;
    const std::string kind = idsFromFile ? (one ? "id " : "ids ") : (one ? "row " : "rows ");
    return std::to_string(outliers) + (one ? " particle" : " particles") + " of " +
           std::to_string(count) + " (" + kind + ids + ") " + (one ? "lies" : "lie") +
           " outside the box holding the others (" + boundsText(box) + "), up to " +
           number(reach()) + " beyond it; " + what + " use that box, not the full bounds (" +
           boundsText(full) + ")";
}

bool extentFence(std::array<std::vector<double>, 3>& sample, std::array<double, 3>& lo,
                 std::array<double, 3>& hi) {
    bool fenced = false;
    for (std::size_t a = 0; a < 3; ++a) {
        const double qlo = quantile(sample[a], Extent::kQuantile);
        const double qhi = quantile(sample[a], 1.0 - Extent::kQuantile);
        const double width = qhi - qlo;
        if (width > 0) {
            lo[a] = qlo - width, hi[a] = qhi + width;
            fenced = true;
        } else {
            lo[a] = -INFINITY, hi[a] = INFINITY;
        }
    }
    return fenced;
}

void ExtentScan::add(std::span<const float> offsets, std::size_t first) {
    for (std::size_t i = 0; i < offsets.size() / 3; ++i) {
        const float* p = &offsets[3 * i];
        const glm::dvec3 q(p[0], p[1], p[2]);
        all.extend(q);
        if (q.x >= lo[0] && q.x <= hi[0] && q.y >= lo[1] && q.y <= hi[1] && q.z >= lo[2] &&
            q.z <= hi[2]) {
            inliers.extend(q);
            continue;
        }
        if (outliers.size() < Extent::kNamed) outliers.push_back(std::int64_t(first + i));
        ++outlierCount;
    }
}

void ExtentScan::finish(Extent& e, const glm::dvec3& origin) const {
    e.outliers = outlierCount;
    if (outlierCount == 0) return;  // keep the exact double bounds
    // A side no outlier lies beyond keeps the exact double bound; the others are float
    // offsets from the origin (relative to the extent, not to the distance from zero).
    for (int a = 0; a < 3; ++a) {
        e.box.lo[a] = inliers.lo[a] == all.lo[a] ? e.full.lo[a] : origin[a] + inliers.lo[a];
        e.box.hi[a] = inliers.hi[a] == all.hi[a] ? e.full.hi[a] : origin[a] + inliers.hi[a];
    }
}

Extent robustExtent(const ParticleStep& step) {
    Extent e;
    e.full = step.bounds;
    e.box = step.bounds;
    const std::size_t n = step.count();
    e.count = n;
    e.idsFromFile = step.idsFromFile && step.ids.size() == n;
    if (n < Extent::kMinForFence) return e;

    // The fence, per axis, in offsets from the step's origin (offsets are what is stored).
    const std::size_t stride = std::max<std::size_t>(1, n / Extent::kSample);
    std::array<std::vector<double>, 3> sample;
    for (std::size_t a = 0; a < 3; ++a) {
        sample[a].reserve(n / stride + 1);
        for (std::size_t i = 0; i < n; i += stride)
            sample[a].push_back(double(step.offsets[3 * i + a]));
    }
    ExtentScan scan;
    if (!extentFence(sample, scan.lo, scan.hi)) return e;
    scan.add(step.offsets, 0);
    if (step.ids.size() == n)
        for (std::int64_t& id : scan.outliers) id = step.ids[std::size_t(id)];
    e.outlierIds = scan.outliers;
    scan.finish(e, step.origin);
    return e;
}

std::string boundsText(const Bounds& b) {
    if (b.empty()) return "(empty)";
    std::string s;
    for (int a = 0; a < 3; ++a)
        s += std::string(a ? " x " : "") + "[" + number(b.lo[a]) + ", " + number(b.hi[a]) + "]";
    return s;
}

}  // namespace plume::ingest
