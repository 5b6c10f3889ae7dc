// SPDX-License-Identifier: MIT
#include "plume/render/Silhouettes.h"

#include <algorithm>

namespace plume::render {

double linearDepth(double d, double n, double f) noexcept {
    return n * f / (f - d * (f - n));
}

double windowDepth(double z, double n, double f) noexcept {
    return (f - n * f / z) / (f - n);
}

std::vector<float> depthLaplacian(const std::vector<float>& z, int w, int h) {
    std::vector<float> out(z.size(), 0.0f);
    if (z.size() != std::size_t(w) * std::size_t(h) || w <= 0 || h <= 0) return out;
    auto at = [&](int x, int y) {
        return z[std::size_t(std::clamp(y, 0, h - 1)) * std::size_t(w) +
                 std::size_t(std::clamp(x, 0, w - 1))];
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float c = at(x, y);
            float sum = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    if (dx || dy) sum += std::max(at(x + dx, y + dy) - c, 0.0f);
            out[std::size_t(y) * std::size_t(w) + std::size_t(x)] = sum;
        }
    return out;
}

std::vector<std::uint8_t> depthEdges(const std::vector<float>& z, int w, int h, double threshold) {
    const std::vector<float> l = depthLaplacian(z, w, h);
    std::vector<std::uint8_t> e(l.size());
    for (std::size_t i = 0; i < l.size(); ++i) e[i] = double(l[i]) > threshold ? 1 : 0;
    return e;
}

}  // namespace plume::render
