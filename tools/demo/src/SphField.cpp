// SPDX-License-Identifier: MIT
#include "SphField.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace plume::demo {

SphField::SphField(const SphParams& params, const SphFrames& frames)
    : mParams(params),
      mFrames(frames),
      mKernel(params.h()),
      mSpacing(params.spacing),
      mGrids(frames.frameCount()) {
    const auto tank = params.tank();
    for (int a = 0; a < 3; ++a)
        mNodes[a] = static_cast<std::size_t>(std::lround(tank[a] / mSpacing)) + 1;
}

void SphField::prepare(std::size_t first, std::size_t last) {
    for (std::size_t f = 0; f < first && f < mGrids.size(); ++f)
        std::vector<Node>().swap(mGrids[f]);
    last = std::min(last, mGrids.size() - 1);
    bool ready = true;
    for (std::size_t f = first; f <= last; ++f) ready = ready && !mGrids[f].empty();
    if (ready) return;
    // Building a few frames ahead gives the threads one frame each.
    constexpr std::size_t kAhead = 8;
    std::vector<std::size_t> missing;
    for (std::size_t f = first; f <= last + kAhead && f < mGrids.size(); ++f)
        if (mGrids[f].empty()) missing.push_back(f);
    // One frame per task: each grid is summed serially, so its values never depend on
    // how the frames were shared out.
    tbb::parallel_for(std::size_t(0), missing.size(),
                      [&](std::size_t k) { mGrids[missing[k]] = build(missing[k]); });
}

std::vector<SphField::Node> SphField::build(std::size_t frame) const {
    const std::size_t count = mNodes[0] * mNodes[1] * mNodes[2];
    std::vector<double> sums(4 * count, 0.0);
    const double volume = mSpacing * mSpacing * mSpacing;
    const double support = mParams.support(), support2 = support * support;
    const auto splat = [&](const double* q, const double* u) {
        std::size_t lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            const double from = std::ceil((q[a] - support) / mSpacing);
            const double to = std::floor((q[a] + support) / mSpacing);
            if (to < 0.0 || from > static_cast<double>(mNodes[a] - 1)) return;
            lo[a] = static_cast<std::size_t>(std::max(from, 0.0));
            hi[a] = std::min(static_cast<std::size_t>(to), mNodes[a] - 1);
        }
        for (std::size_t k = lo[2]; k <= hi[2]; ++k)
            for (std::size_t j = lo[1]; j <= hi[1]; ++j)
                for (std::size_t i = lo[0]; i <= hi[0]; ++i) {
                    const double dx = static_cast<double>(i) * mSpacing - q[0];
                    const double dy = static_cast<double>(j) * mSpacing - q[1];
                    const double dz = static_cast<double>(k) * mSpacing - q[2];
                    const double r2 = dx * dx + dy * dy + dz * dz;
                    if (r2 >= support2) continue;
                    const double w = volume * mKernel.value(std::sqrt(r2));
                    double* node = &sums[4 * (i + mNodes[0] * (j + mNodes[1] * k))];
                    for (int c = 0; c < 3; ++c) node[c] += w * u[c];
                    node[3] += w;
                }
    };
    const float* xyz = mFrames.positionsAt(frame);
    const float* vel = mFrames.velocitiesAt(frame);
    const auto tank = mParams.tank();
    for (std::size_t p = 0; p < mFrames.particles; ++p) {
        const double x[3] = {xyz[3 * p], xyz[3 * p + 1], xyz[3 * p + 2]};
        const double v[3] = {vel[3 * p], vel[3 * p + 1], vel[3 * p + 2]};
        splat(x, v);
        // The images make w ~1 up to the walls and cancel the velocity normal to them there.
        forEachMirror(tank, support, x, v, splat);
    }
    std::vector<Node> grid(count);
    for (std::size_t n = 0; n < count; ++n)
        for (int c = 0; c < 4; ++c) grid[n].value[c] = static_cast<float>(sums[4 * n + c]);
    return grid;
}

void SphField::blend(std::size_t frame, double s, Snapshot& out) const {
    const std::vector<Node>& now = mGrids[frame];
    const std::vector<Node>& next = mGrids[frame + 1];
    out.mNodes.resize(now.size());
    for (int a = 0; a < 3; ++a) out.mCount[a] = mNodes[a];
    out.mInvSpacing = 1.0 / mSpacing;
    const auto b = static_cast<float>(s), a = 1.0f - b;
    for (std::size_t n = 0; n < now.size(); ++n)
        for (int c = 0; c < 4; ++c)
            out.mNodes[n].value[c] = a * now[n].value[c] + b * next[n].value[c];
}

SphField::Sample SphField::Snapshot::sample(const double* p) const {
    std::size_t offset = 0, stride = 1;
    float f[3];
    for (int a = 0; a < 3; ++a) {
        const double x = std::clamp(p[a] * mInvSpacing, 0.0, static_cast<double>(mCount[a] - 1));
        const std::size_t cell = std::min(static_cast<std::size_t>(x), mCount[a] - 2);
        f[a] = static_cast<float>(x - static_cast<double>(cell));
        offset += stride * cell;
        stride *= mCount[a];
    }
    const std::size_t dy = mCount[0], dz = mCount[0] * mCount[1];
    const Node* n = mNodes.data() + offset;
    const auto lerp = [](float a, float b, float t) { return a + t * (b - a); };
    float m[4];
    for (int c = 0; c < 4; ++c) {
        const float y0 = lerp(n[0].value[c], n[1].value[c], f[0]);
        const float y1 = lerp(n[dy].value[c], n[dy + 1].value[c], f[0]);
        const float y2 = lerp(n[dz].value[c], n[dz + 1].value[c], f[0]);
        const float y3 = lerp(n[dz + dy].value[c], n[dz + dy + 1].value[c], f[0]);
        m[c] = lerp(lerp(y0, y1, f[1]), lerp(y2, y3, f[1]), f[2]);
    }
    Sample out{{0.0, 0.0, 0.0}, m[3]};
    if (m[3] > 0.0f) {
        const double inverse = 1.0 / static_cast<double>(m[3]);
        for (int c = 0; c < 3; ++c) out.velocity[c] = inverse * m[c];
    }
    return out;
}

}  // namespace plume::demo
