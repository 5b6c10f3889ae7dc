// SPDX-License-Identifier: MIT
// The AO entry on disk: "PLUMEAO1", a version, the key it was computed under (source, step,
// density and AO parameters), the grid frame, the block origins and the uint8 values, and an
// FNV-1a checksum of everything before it. A few hundred kB for a 1M-particle step: no Blosc.
#include "plume/cache/OcclusionProduct.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "AtomicFile.h"
#include "plume/Error.h"
#include "plume/Hash.h"
#include "plume/cache/DiskCache.h"

namespace plume::cache {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'P', 'L', 'U', 'M', 'E', 'A', 'O', '1'};
constexpr std::uint32_t kVersion = 1;

struct Writer {
    std::string bytes;
    template <class T>
    void put(const T& v) {
        bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    void put(const std::string& s) {
        put(std::uint64_t(s.size()));
        bytes += s;
    }
};

struct ReaderCursor {
    const std::string& bytes;
    std::size_t pos = 0;
    template <class T>
    T get() {
        if (pos + sizeof(T) > bytes.size()) throw plume::Error("truncated");
        T v;
        std::memcpy(&v, bytes.data() + pos, sizeof v);
        pos += sizeof v;
        return v;
    }
    std::string getString() {
        const auto n = get<std::uint64_t>();
        if (n > bytes.size() - pos) throw plume::Error("truncated");
        std::string s = bytes.substr(pos, n);
        pos += n;
        return s;
    }
};

/// The header fields that must match for an entry to be used.
void putKey(Writer& w, const ingest::SourceIdentity& source, const DensityParams& d, const OcclusionParams& ao,
            std::size_t step) {
    w.put(source.key());
    w.put(std::uint64_t(step));
    w.put(d.radius), w.put(d.voxelSize), w.put(d.frameOrigin);
    w.put(std::int32_t(ao.samples)), w.put(ao.distance), w.put(ao.extinction), w.put(std::uint8_t(ao.fromStepDensity));
}

}  // namespace

std::string OcclusionParams::key() const {
    std::uint64_t h = fnv1a(&samples, sizeof samples);
    h = fnv1a(&distance, sizeof distance, h);
    h = fnv1a(&extinction, sizeof extinction, h);
    const std::uint8_t f = fromStepDensity;
    return hex16(fnv1a(&f, 1, h));
}

fs::path occlusionPath(const DiskCache& disk, const ingest::SourceIdentity& source, const DensityParams& density,
                       const OcclusionParams& ao, std::size_t step) {
    char name[80];
    std::snprintf(name, sizeof name, "step%06zu.ao-%s.bin", step, ao.key().c_str());
    return disk.folder(source, density) / name;
}

std::optional<kernels::OcclusionGrid> loadOcclusion(const DiskCache& disk, const ingest::SourceIdentity& source,
                                                    const DensityParams& density, const OcclusionParams& ao,
                                                    std::size_t step, std::vector<std::string>* warnings) {
    const fs::path path = occlusionPath(disk, source, density, ao, step);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return std::nullopt;
    try {
        std::ifstream f(path, std::ios::binary);
        std::ostringstream ss;
        ss << f.rdbuf();
        const std::string bytes = ss.str();
        if (!f && !f.eof()) throw plume::Error("cannot read");
        if (bytes.size() < sizeof kMagic + 12 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
            throw plume::Error("not an AO entry (bad magic)");
        std::uint64_t stored;
        std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
        if (fnv1a(bytes.data(), bytes.size() - 8) != stored) throw plume::Error("checksum mismatch (the file is damaged)");
        ReaderCursor r{bytes, sizeof kMagic};
        if (r.get<std::uint32_t>() != kVersion) throw plume::Error("another format version");
        Writer key;
        putKey(key, source, density, ao, step);
        if (bytes.compare(r.pos, key.bytes.size(), key.bytes) != 0)
            throw plume::Error("computed for another source, step or parameters");
        r.pos += key.bytes.size();
        kernels::OcclusionGrid g;
        g.frame.origin = r.get<std::array<double, 3>>();
        g.frame.voxelSize = r.get<double>();
        g.computedVoxels = r.get<std::uint64_t>();
        const auto blocks = r.get<std::uint64_t>();
        if (blocks > (bytes.size() - r.pos) / (12 + kernels::OcclusionGrid::kVoxels)) throw plume::Error("truncated");
        g.origins.resize(blocks);
        for (auto& o : g.origins) o = r.get<std::array<std::int32_t, 3>>();
        g.values.assign(bytes.begin() + std::ptrdiff_t(r.pos),
                        bytes.begin() + std::ptrdiff_t(r.pos + blocks * kernels::OcclusionGrid::kVoxels));
        r.pos += blocks * kernels::OcclusionGrid::kVoxels;
        if (r.pos + 8 != bytes.size()) throw plume::Error("trailing bytes");
        return g;
    } catch (const std::exception& e) {
        if (warnings) warnings->push_back(path.string() + ": unusable AO cache entry, recomputing: " + e.what());
        return std::nullopt;
    }
}

std::size_t storeOcclusion(const DiskCache& disk, const ingest::SourceIdentity& source, const DensityParams& density,
                           const OcclusionParams& ao, std::size_t step, const kernels::OcclusionGrid& grid) {
    Writer w;
    w.bytes.append(kMagic, sizeof kMagic);
    w.put(kVersion);
    putKey(w, source, density, ao, step);
    w.put(grid.frame.origin), w.put(grid.frame.voxelSize);
    w.put(std::uint64_t(grid.computedVoxels));
    w.put(std::uint64_t(grid.origins.size()));
    for (const auto& o : grid.origins) w.put(o);
    w.bytes.append(reinterpret_cast<const char*>(grid.values.data()), grid.values.size());
    w.put(fnv1a(w.bytes.data(), w.bytes.size()));
    const fs::path path = occlusionPath(disk, source, density, ao, step);
    publishAtomically(path, [&](const fs::path& tmp) {
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f) throw plume::Error(std::string("cannot create: ") + std::strerror(errno));
        const bool ok = std::fwrite(w.bytes.data(), 1, w.bytes.size(), f) == w.bytes.size();
        if (std::fclose(f) != 0 || !ok) throw plume::Error("short write");
    });
    return w.bytes.size();
}

}  // namespace plume::cache
