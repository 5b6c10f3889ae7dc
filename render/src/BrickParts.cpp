// SPDX-License-Identifier: MIT
#include "BrickParts.h"

#include <algorithm>
#include <limits>
#include <string>

#include "BrickVolume.h"
#include "plume/Error.h"

namespace plume::render {

namespace {

// The parts' ranges of one brick whose texel (i, j, k) is at(i, j, k): a texel on local 4
// belongs to the parts on both sides.
template <class At>
void brickParts(At at, float* lo, float* hi) {
    for (int p = 0; p < 8; ++p)
        lo[p] = std::numeric_limits<float>::max(), hi[p] = std::numeric_limits<float>::lowest();
    for (int k = 0; k < 9; ++k)
        for (int j = 0; j < 9; ++j)
            for (int i = 0; i < 9; ++i) {
                const float d = at(i, j, k);
                for (int pz = k > 4 ? 1 : 0; pz <= (k < 4 ? 0 : 1); ++pz)
                    for (int py = j > 4 ? 1 : 0; py <= (j < 4 ? 0 : 1); ++py)
                        for (int px = i > 4 ? 1 : 0; px <= (i < 4 ? 0 : 1); ++px) {
                            const int p = px | py << 1 | pz << 2;
                            lo[p] = std::min(lo[p], d), hi[p] = std::max(hi[p], d);
                        }
            }
}

}  // namespace

BrickPartRanges brickPartRanges(const cache::BrickVolume& v) {
    BrickPartRanges r;
    const std::size_t n = v.empty() ? 0 : v.brickMin.size();
    r.lo.resize(8 * n), r.hi.resize(8 * n);
    const auto as = v.atlasSize();
    const std::size_t ax = std::size_t(as[0]), axy = ax * std::size_t(as[1]);
    const std::size_t sx = std::size_t(std::max(v.slots[0], 1)),
                      sy = std::size_t(std::max(v.slots[1], 1));
    for (std::size_t s = 0; s < n; ++s) {
        const std::size_t base = (s % sx) * 9 + (s / sx % sy) * 9 * ax + (s / (sx * sy)) * 9 * axy;
        auto at = [&](int i, int j, int k) {
            return v.texel(base + std::size_t(k) * axy + std::size_t(j) * ax + std::size_t(i));
        };
        brickParts(at, &r.lo[8 * s], &r.hi[8 * s]);
    }
    return r;
}

std::vector<std::uint32_t> packedPage(const std::vector<std::uint32_t>& page,
                                      const std::array<int, 3>& slots) {
    for (int a = 0; a < 3; ++a)
        if (slots[std::size_t(a)] > 255)
            throw plume::Error("the brick atlas has " + std::to_string(slots[std::size_t(a)]) +
                               " bricks along an axis: the page entry holds at most 255");
    std::vector<std::uint32_t> out(page.size(), 0);
    const std::uint32_t sx = std::uint32_t(std::max(slots[0], 1)),
                        sy = std::uint32_t(std::max(slots[1], 1));
    for (std::size_t i = 0; i < page.size(); ++i)
        if (const std::uint32_t e = page[i]; e != 0) {
            const std::uint32_t s = e - 1;
            out[i] = (s % sx + 1) | (s / sx % sy + 1) << 8 | (s / (sx * sy) + 1) << 16;
        }
    return out;
}

std::vector<std::uint32_t> withPartMasks(const std::vector<std::uint32_t>& packed,
                                         const std::vector<std::uint32_t>& page,
                                         const std::vector<std::uint8_t>& masks,
                                         std::size_t& wholeBricks, std::size_t& parts) {
    std::vector<std::uint32_t> out = packed;
    wholeBricks = parts = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
        const std::uint32_t e = page[i];
        if (e == 0 || e > masks.size()) continue;
        const std::uint32_t m = masks[e - 1];
        out[i] |= m << kPartMaskShift;
        if (m == kAllPartsTransparent)
            ++wholeBricks;
        else
            for (std::uint32_t b = m; b; b &= b - 1) ++parts;
    }
    return out;
}

SampledCells sampledCells(const std::vector<std::uint32_t>& marked, const std::array<int, 3>& dim,
                          bool parts) {
    SampledCells c;
    const bool fine = parts && dim[0] <= 511 && dim[1] <= 511 && dim[2] <= 511;
    const int f = fine ? 2 : 1;
    c.dim = {dim[0] * f, dim[1] * f, dim[2] * f};
    c.voxels = 8 / f;
    const std::size_t nx = std::size_t(std::max(c.dim[0], 0)),
                      ny = std::size_t(std::max(c.dim[1], 0)),
                      nz = std::size_t(std::max(c.dim[2], 0));
    c.cells.assign(nx * ny * nz, 0);
    for (std::size_t z = 0; z < nz; ++z)
        for (std::size_t y = 0; y < ny; ++y)
            for (std::size_t x = 0; x < nx; ++x) {
                const std::size_t b =
                    (z / std::size_t(f) * std::size_t(dim[1]) + y / std::size_t(f)) *
                        std::size_t(dim[0]) +
                    x / std::size_t(f);
                const std::uint32_t e = marked[b], m = e >> kPartMaskShift;
                if (e == 0 || m == kAllPartsTransparent) continue;
                const std::uint32_t part = fine ? std::uint32_t(x & 1) | std::uint32_t(y & 1) << 1 |
                                                      std::uint32_t(z & 1) << 2
                                                : 8u;
                if (part < 8 && (m >> part & 1u)) continue;
                c.cells[(z * ny + y) * nx + x] = 1;
            }
    return c;
}

}  // namespace plume::render
