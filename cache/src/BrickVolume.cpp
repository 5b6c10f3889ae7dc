// SPDX-License-Identifier: MIT
#include "plume/cache/BrickVolume.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <unordered_map>

#include "plume/Error.h"
#include "plume/kernels/Kde.h"

namespace plume::cache {

namespace {

std::uint64_t key(int x, int y, int z) {
    return (std::uint64_t(std::uint32_t(x)) << 42) ^
           (std::uint64_t(std::uint32_t(y) & 0x1fffff) << 21) ^ (std::uint32_t(z) & 0x1fffff);
}

}  // namespace

const char* texelFormatName(TexelFormat f) noexcept {
    return f == TexelFormat::F32 ? "f32" : f == TexelFormat::U16 ? "u16" : "u8";
}

BrickVolume buildBrickVolume(const kernels::KdeBlocks& b, const kernels::GridFrame& frame) {
    BrickVolume v;
    v.origin = frame.origin;
    v.voxelSize = frame.voxelSize;
    const std::size_t n = b.blockCount();
    v.bricks = n;
    v.activeVoxels = b.activeVoxels;
    if (n == 0) return v;
    std::array<int, 3> lo{INT_MAX, INT_MAX, INT_MAX}, hi{INT_MIN, INT_MIN, INT_MIN};
    std::unordered_map<std::uint64_t, std::size_t> index;
    index.reserve(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
        std::array<int, 3> c;
        for (int a = 0; a < 3; ++a) {
            c[std::size_t(a)] = b.origins[i][std::size_t(a)] >> 3;  // floor division by 8
            lo[std::size_t(a)] = std::min(lo[std::size_t(a)], c[std::size_t(a)]);
            hi[std::size_t(a)] = std::max(hi[std::size_t(a)], c[std::size_t(a)]);
        }
        index[key(c[0], c[1], c[2])] = i;
    }
    v.blockLo = lo;
    std::size_t pages = 1;
    for (int a = 0; a < 3; ++a) {
        v.pageDim[std::size_t(a)] = hi[std::size_t(a)] - lo[std::size_t(a)] + 1;
        pages *= std::size_t(v.pageDim[std::size_t(a)]);
    }
    if (pages > (std::size_t(1) << 26))
        throw plume::Error("the step's active region spans " + std::to_string(pages) +
                           " blocks: too sparse for one page table (use a larger voxel size)");
    // The atlas: bricks in a near-cubic arrangement, within 2048 texels per axis.
    const int side = int(std::ceil(std::cbrt(double(n))));
    v.slots = {std::min(side, 227), std::min(side, 227), 1};
    v.slots[2] =
        int((n + std::size_t(v.slots[0] * v.slots[1]) - 1) / std::size_t(v.slots[0] * v.slots[1]));
    if (v.slots[2] > 227)
        throw plume::Error("the step has too many active blocks for one 3D texture atlas");
    const auto as = v.atlasSize();
    const std::size_t texels = std::size_t(as[0]) * std::size_t(as[1]) * std::size_t(as[2]);
    v.density.assign(texels, 0.0f);
    const bool grad = !b.gradient.empty();
    if (grad) v.gradient.assign(3 * texels, 0.0f);
    v.page.assign(pages, 0);
    v.brickMin.assign(n, 0.0f);
    v.brickMax.assign(n, 0.0f);

    constexpr int B = BrickVolume::kBrick;
    for (std::size_t i = 0; i < n; ++i) {
        const int cx = b.origins[i][0] >> 3, cy = b.origins[i][1] >> 3, cz = b.origins[i][2] >> 3;
        const std::size_t p =
            (std::size_t(cz - lo[2]) * std::size_t(v.pageDim[1]) + std::size_t(cy - lo[1])) *
                std::size_t(v.pageDim[0]) +
            std::size_t(cx - lo[0]);
        v.page[p] = std::uint32_t(i + 1);
        const int sx = int(i % std::size_t(v.slots[0])),
                  sy = int(i / std::size_t(v.slots[0]) % std::size_t(v.slots[1])),
                  sz = int(i / std::size_t(v.slots[0] * v.slots[1]));
        float dmin = INFINITY, dmax = -INFINITY;
        // The brick's 9^3 texels: voxel (x, y, z) of this block, x, y or z = 8 from a neighbour.
        for (int z = 0; z < B; ++z)
            for (int y = 0; y < B; ++y)
                for (int x = 0; x < B; ++x) {
                    std::size_t src = i;
                    int lx = x, ly = y, lz = z;
                    if (x == 8 || y == 8 || z == 8) {
                        const auto it =
                            index.find(key(cx + (x == 8), cy + (y == 8), cz + (z == 8)));
                        if (it == index.end()) {  // empty neighbour: stays 0, and 0 is in the range
                            dmin = std::min(dmin, 0.0f), dmax = std::max(dmax, 0.0f);
                            continue;
                        }
                        src = it->second;
                        lx = x & 7, ly = y & 7, lz = z & 7;
                    }
                    const std::size_t off = std::size_t((lx << 6) | (ly << 3) | lz);
                    const std::size_t t =
                        (std::size_t(sz * B + z) * std::size_t(as[1]) + std::size_t(sy * B + y)) *
                            std::size_t(as[0]) +
                        std::size_t(sx * B + x);
                    v.density[t] = b.density[src * 512 + off];
                    dmin = std::min(dmin, v.density[t]), dmax = std::max(dmax, v.density[t]);
                    if (grad)
                        for (int c = 0; c < 3; ++c)
                            v.gradient[3 * t + std::size_t(c)] =
                                b.gradient[3 * (src * 512 + off) + std::size_t(c)];
                }
        v.brickMin[i] = dmin, v.brickMax[i] = dmax;
    }
    return v;
}

namespace {

template <class Code>
std::vector<Code> codesOf(const std::vector<float>& density, float maxCode, float scale) {
    std::vector<Code> out(density.size());
    for (std::size_t t = 0; t < density.size(); ++t)
        out[t] = Code(std::lround(std::clamp(density[t] * scale, 0.0f, maxCode)));
    return out;
}

}  // namespace

BrickVolume quantise(BrickVolume v, TexelFormat format, double maxDensity) {
    if (format == TexelFormat::F32) return v;
    v.gradient = {};
    v.format = format;
    float top = 0;
    for (float m : v.brickMax) top = std::max(top, m);
    // The unit is the step's maximum (or the bricks' own, should the two ever disagree), so no
    // texel clips; an empty or all-zero step keeps 1 (every code 0).
    const float unit = std::max(float(maxDensity), top);
    v.unit = unit > 0 && std::isfinite(unit) ? unit : 1.0f;
    const float maxCode = format == TexelFormat::U16 ? 65535.0f : 255.0f;
    const float scale = maxCode / v.unit;
    if (format == TexelFormat::U16)
        v.codes16 = codesOf<std::uint16_t>(v.density, maxCode, scale);
    else
        v.codes8 = codesOf<std::uint8_t>(v.density, maxCode, scale);
    std::vector<float>().swap(v.density);
    // Rounding is monotonic: the range of the codes is the codes of the range.
    const auto decode = [&](float x) {
        return std::round(std::clamp(x * scale, 0.0f, maxCode)) * (v.unit / maxCode);
    };
    for (std::size_t i = 0; i < v.bricks; ++i)
        v.brickMin[i] = decode(v.brickMin[i]), v.brickMax[i] = decode(v.brickMax[i]);
    return v;
}

std::uint32_t BrickVolume::pageAt(const double u[3]) const noexcept {
    std::size_t p = 0, stride = 1;
    for (int a = 0; a < 3; ++a) {
        const double c = std::floor(u[a] / 8.0) - blockLo[std::size_t(a)];
        if (!(c >= 0 && c < pageDim[std::size_t(a)])) return 0;
        p += std::size_t(c) * stride;
        stride *= std::size_t(pageDim[std::size_t(a)]);
    }
    return page[p];
}

float BrickVolume::voxel(int i, int j, int k, int component) const noexcept {
    const double u[3] = {double(i), double(j), double(k)};
    const std::uint32_t s = pageAt(u);
    if (s == 0) return 0.0f;
    const std::size_t slot = s - 1;
    const int sx = int(slot % std::size_t(slots[0])),
              sy = int(slot / std::size_t(slots[0]) % std::size_t(slots[1])),
              sz = int(slot / std::size_t(slots[0] * slots[1]));
    const auto as = atlasSize();
    const std::size_t t = (std::size_t(sz * kBrick + (k & 7)) * std::size_t(as[1]) +
                           std::size_t(sy * kBrick + (j & 7))) *
                              std::size_t(as[0]) +
                          std::size_t(sx * kBrick + (i & 7));
    return component == 0 ? texel(t) : gradient[3 * t + std::size_t(component - 1)];
}

double BrickVolume::sample(const double u[3], int component) const noexcept {
    // As the GPU does it: inside the block holding u, filtering the brick (with its apron).
    if (pageAt(u) == 0) return 0.0;
    const int i0[3] = {int(std::floor(u[0])), int(std::floor(u[1])), int(std::floor(u[2]))};
    const double f[3] = {u[0] - i0[0], u[1] - i0[1], u[2] - i0[2]};
    double s = 0;
    for (int c = 0; c < 8; ++c) {
        const int a = c >> 2 & 1, b = c >> 1 & 1, d = c & 1;
        const double w = (a ? f[0] : 1 - f[0]) * (b ? f[1] : 1 - f[1]) * (d ? f[2] : 1 - f[2]);
        if (w != 0) s += w * voxel(i0[0] + a, i0[1] + b, i0[2] + d, component);
    }
    return s;
}

}  // namespace plume::cache
