// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include "plume/ingest/Error.h"
#include "plume/ingest/Reader.h"

namespace plume::ingest {

struct StepAssembler::Impl {
    ParticleStep step;
    std::size_t declared = 0;
    std::size_t seen = 0;
    bool originSet = false;
    std::vector<std::size_t> dropped;  // row indices, ascending
    std::string context;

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

StepAssembler::StepAssembler(std::size_t index, double time, std::size_t count,
                             std::string context)
    : mImpl(std::make_unique<Impl>()) {
    mImpl->step.index = index;
    mImpl->step.time = time;
    mImpl->declared = count;
    mImpl->context = std::move(context);
    mImpl->step.offsets.reserve(3 * count);
}

StepAssembler::~StepAssembler() = default;

std::size_t StepAssembler::rowsSeen() const noexcept { return mImpl->seen; }

void StepAssembler::positions(std::size_t first, const double* x, const double* y,
                              const double* z, std::size_t n) {
    Impl& m = *mImpl;
    if (first != m.seen || first + n > m.declared)
        throw IngestError(m.context, "", m.step.index,
                          "internal: position rows out of order or beyond the declared count");
    if (!m.originSet) {
        // Origin: the per-axis median of (a sample of) this first chunk's finite positions.
        // Float offsets are then accurate relative to the bulk of the cloud wherever it
        // sits, and one runaway particle far away cannot ruin the precision of the rest
        // (a bounds centre would put the origin halfway to it).
        std::vector<double> sx, sy, sz;
        const std::size_t stride = std::max<std::size_t>(1, n / 4096);
        for (std::size_t i = 0; i < n; i += stride)
            if (std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(z[i]))
                sx.push_back(x[i]), sy.push_back(y[i]), sz.push_back(z[i]);
        if (!sx.empty()) {
            auto median = [](std::vector<double>& v) {
                std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
                return v[v.size() / 2];
            };
            m.step.origin = glm::dvec3(median(sx), median(sy), median(sz));
            m.originSet = true;
        }
    }
    const glm::dvec3 o = m.step.origin;
    for (std::size_t i = 0; i < n; ++i) {
        if (!(std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(z[i]))) {
            m.dropped.push_back(first + i);
            continue;
        }
        const glm::dvec3 p(x[i], y[i], z[i]);
        const glm::dvec3 d = p - o;
        // Finite inputs can still overflow a float offset (|p - o| > 3.4e38).
        const float fx = static_cast<float>(d.x), fy = static_cast<float>(d.y),
                    fz = static_cast<float>(d.z);
        if (!(std::isfinite(fx) && std::isfinite(fy) && std::isfinite(fz))) {
            m.dropped.push_back(first + i);
            continue;
        }
        m.step.offsets.insert(m.step.offsets.end(), {fx, fy, fz});
        m.step.bounds.extend(p);
    }
    m.seen += n;
}

void StepAssembler::ids(std::vector<std::int64_t> rowIds) {
    Impl& m = *mImpl;
    if (rowIds.size() != m.declared)
        throw IngestError(m.context, "", m.step.index,
                          std::to_string(rowIds.size()) + " ids for " +
                              std::to_string(m.declared) + " particles");
    m.step.ids = m.compact(std::move(rowIds), 1);
    m.step.idsFromFile = true;
}

void StepAssembler::attribute(std::string name, int components, std::vector<float> rowValues) {
    Impl& m = *mImpl;
    if (components < 1 || rowValues.size() != m.declared * static_cast<std::size_t>(components))
        throw IngestError(m.context, name, m.step.index,
                          std::to_string(rowValues.size()) + " values for " +
                              std::to_string(m.declared) + " particles");
    m.step.attributes.push_back(
        {std::move(name), components,
         m.compact(std::move(rowValues), static_cast<std::size_t>(components))});
}

void StepAssembler::warn(std::string message) { mImpl->step.warnings.push_back(std::move(message)); }

ParticleStep StepAssembler::finish() {
    Impl& m = *mImpl;
    if (m.seen != m.declared)
        throw IngestError(m.context, "", m.step.index,
                          "only " + std::to_string(m.seen) + " of " + std::to_string(m.declared) +
                              " positions were read");
    if (!m.step.idsFromFile) {
        m.step.ids.clear();
        m.step.ids.reserve(m.step.count());
        std::size_t d = 0;
        for (std::size_t r = 0; r < m.declared; ++r) {
            if (d < m.dropped.size() && m.dropped[d] == r) {
                ++d;
                continue;
            }
            m.step.ids.push_back(static_cast<std::int64_t>(r));
        }
    }
    m.step.droppedNonFinite = m.dropped.size();
    if (!m.dropped.empty())
        m.step.warnings.push_back(m.context + " (step " + std::to_string(m.step.index) + "): " +
                                  std::to_string(m.dropped.size()) +
                                  " particles with a NaN/Inf position dropped");
    return std::move(m.step);
}

}  // namespace plume::ingest
