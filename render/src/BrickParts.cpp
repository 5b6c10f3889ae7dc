// SPDX-License-Identifier: MIT
#include "BrickParts.h"

#include <algorithm>
#include <limits>
#include <string>

#include "BrickVolume.h"
#include "plume/Error.h"

namespace plume::render {

namespace {

// The parts' ranges of every brick, texels of type T decoded as BrickVolume::texel() does (times
// `scale`; a texel on local 4 belongs to the parts on both sides). Per row of 9 texels the two
// halves' ranges first, then the rows of each part: the upload pays this for every step.
template <class T>
void partRanges(const T* texels, float scale, const cache::BrickVolume& v, BrickPartRanges& r) {
    const auto as = v.atlasSize();
    const std::size_t ax = std::size_t(as[0]), axy = ax * std::size_t(as[1]);
    const std::size_t sx = std::size_t(std::max(v.slots[0], 1)),
                      sy = std::size_t(std::max(v.slots[1], 1));
    float rowLo[2][9][9], rowHi[2][9][9];  // [half][z][y]
    for (std::size_t s = 0; s < r.slots(); ++s) {
        const T* brick = texels + (s % sx) * 9 + (s / sx % sy) * 9 * ax + (s / (sx * sy)) * 9 * axy;
        for (int z = 0; z < 9; ++z)
            for (int y = 0; y < 9; ++y) {
                const T* row = brick + std::size_t(z) * axy + std::size_t(y) * ax;
                T lo0 = row[0], hi0 = row[0];
                for (int x = 1; x <= 4; ++x)
                    lo0 = std::min(lo0, row[x]), hi0 = std::max(hi0, row[x]);
                T lo1 = row[4], hi1 = row[4];
                for (int x = 5; x <= 8; ++x)
                    lo1 = std::min(lo1, row[x]), hi1 = std::max(hi1, row[x]);
                rowLo[0][z][y] = float(lo0) * scale, rowHi[0][z][y] = float(hi0) * scale;
                rowLo[1][z][y] = float(lo1) * scale, rowHi[1][z][y] = float(hi1) * scale;
            }
        for (int p = 0; p < 8; ++p) {
            const int px = p & 1, y0 = (p >> 1 & 1) * 4, z0 = (p >> 2 & 1) * 4;
            float lo = rowLo[px][z0][y0], hi = rowHi[px][z0][y0];
            for (int z = z0; z <= z0 + 4; ++z)
                for (int y = y0; y <= y0 + 4; ++y)
                    lo = std::min(lo, rowLo[px][z][y]), hi = std::max(hi, rowHi[px][z][y]);
            r.lo[8 * s + std::size_t(p)] = lo, r.hi[8 * s + std::size_t(p)] = hi;
        }
    }
}

}  // namespace

BrickPartRanges brickPartRanges(const cache::BrickVolume& v) {
    BrickPartRanges r;
    const std::size_t n = v.empty() ? 0 : v.brickMin.size();
    r.lo.resize(8 * n), r.hi.resize(8 * n);
    if (n == 0) return r;
    // As BrickVolume::texel() decodes.
    switch (v.format) {
        case cache::TexelFormat::F32:
            partRanges(v.density.data(), 1.0f, v, r);
            break;
        case cache::TexelFormat::U16:
            partRanges(v.codes16.data(), v.unit / 65535.0f, v, r);
            break;
        case cache::TexelFormat::U8:
            partRanges(v.codes8.data(), v.unit / 255.0f, v, r);
            break;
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
