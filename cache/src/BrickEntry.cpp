// SPDX-License-Identifier: MIT
#include "BrickEntry.h"

#include <cmath>
#include <cstring>

#include "BinaryEntry.h"
#include "plume/Error.h"

namespace plume::cache {

namespace {

constexpr char kMagic[8] = {'P', 'L', 'B', 'R', 'I', 'C', 'K', '1'};
constexpr std::uint64_t kMaxPages = std::uint64_t(1) << 26;  // as buildBrickVolume allows
constexpr int kMaxSlots = 227;                               // 227 * 9 <= 2048 texels per axis

}  // namespace

std::string brickPayload(const BrickVolume& v) {
    ByteWriter w;
    w.bytes.reserve(128 + v.page.size() * 4 + v.brickMin.size() * 8 +
                    v.texelCount() * texelBytes(v.format));
    w.bytes.append(kMagic, sizeof kMagic);
    w.put(std::uint32_t(v.format));
    w.put(v.unit);
    for (double o : v.origin) w.put(o);
    w.put(v.voxelSize);
    for (int a = 0; a < 3; ++a) w.put(std::int32_t(v.blockLo[std::size_t(a)]));
    for (int a = 0; a < 3; ++a) w.put(std::int32_t(v.pageDim[std::size_t(a)]));
    for (int a = 0; a < 3; ++a) w.put(std::int32_t(v.slots[std::size_t(a)]));
    w.put(std::uint64_t(v.bricks));
    w.put(std::uint64_t(v.activeVoxels));
    w.putAll(v.page);
    w.putAll(v.brickMin);
    w.putAll(v.brickMax);
    if (v.format == TexelFormat::F32)
        w.putAll(v.density);
    else if (v.format == TexelFormat::U16)
        w.putAll(v.codes16);
    else
        w.putAll(v.codes8);
    return std::move(w.bytes);
}

BrickVolume parseBrickPayload(const std::string& payload, TexelFormat format) {
    ByteReader r{payload};
    char magic[8];
    for (char& c : magic) c = r.get<char>();
    if (std::memcmp(magic, kMagic, sizeof kMagic) != 0) throw plume::Error("not a brick payload");
    BrickVolume v;
    v.format = TexelFormat(r.get<std::uint32_t>());
    if (v.format != format)
        throw plume::Error(std::string("holds ") + "other texels than " + texelFormatName(format));
    v.unit = r.get<float>();
    for (double& o : v.origin) o = r.get<double>();
    v.voxelSize = r.get<double>();
    for (int& x : v.blockLo) x = r.get<std::int32_t>();
    std::uint64_t pages = 1;
    for (int& x : v.pageDim) {
        x = r.get<std::int32_t>();
        if (x < 0 || x > (1 << 26)) throw plume::Error("a page table dimension out of range");
        pages *= std::uint64_t(x);
    }
    std::uint64_t slots = 1;
    for (int& x : v.slots) {
        x = r.get<std::int32_t>();
        if (x < 0 || x > kMaxSlots) throw plume::Error("an atlas dimension out of range");
        slots *= std::uint64_t(x);
    }
    v.bricks = std::size_t(r.get<std::uint64_t>());
    v.activeVoxels = r.get<std::uint64_t>();
    if (pages > kMaxPages || v.bricks > slots || v.bricks > pages || !(v.unit > 0) ||
        !std::isfinite(v.unit) || !(v.voxelSize > 0))
        throw plume::Error("inconsistent brick header");
    r.getAll(v.page, v.bricks ? pages : 0);
    r.getAll(v.brickMin, v.bricks);
    r.getAll(v.brickMax, v.bricks);
    const std::size_t texels = v.bricks ? v.texelCount() : 0;
    if (format == TexelFormat::F32)
        r.getAll(v.density, texels);
    else if (format == TexelFormat::U16)
        r.getAll(v.codes16, texels);
    else
        r.getAll(v.codes8, texels);
    if (r.at != payload.size()) throw plume::Error("trailing bytes after the bricks");
    for (std::uint32_t e : v.page)
        if (e > v.bricks) throw plume::Error("a page entry points past the bricks");
    return v;
}

}  // namespace plume::cache
