// SPDX-License-Identifier: MIT
// The AO entry on disk (BinaryEntry.h: magic "PLUMEAO1", payload, FNV-1a checksum, atomic): a
// version, the key it was computed under (source, step, density and AO parameters), the grid
// frame, the block origins and the uint8 values. Under 100 kB for a 1M-particle step: no Blosc.
#include "plume/cache/OcclusionProduct.h"

#include <cstdio>

#include "BinaryEntry.h"
#include "plume/Error.h"
#include "plume/Hash.h"
#include "plume/cache/DiskCache.h"

namespace plume::cache {

namespace fs = std::filesystem;

namespace {

constexpr std::uint32_t kVersion = 1;

/// The header fields that must match for an entry to be used.
void putKey(ByteWriter& w, const ingest::SourceIdentity& source, const DensityParams& d,
            const OcclusionParams& ao, std::size_t step) {
    const std::string key = source.key();
    w.put(std::uint64_t(key.size()));
    w.bytes += key;
    w.put(std::uint64_t(step));
    w.put(d.radius), w.put(d.voxelSize), w.put(d.frameOrigin);
    w.put(std::int32_t(ao.samples)), w.put(ao.distance), w.put(ao.extinction),
        w.put(std::uint8_t(ao.fromStepDensity));
}

}  // namespace

std::string OcclusionParams::key() const {
    std::uint64_t h = fnv1a(&samples, sizeof samples);
    h = fnv1a(&distance, sizeof distance, h);
    h = fnv1a(&extinction, sizeof extinction, h);
    const std::uint8_t f = fromStepDensity;
    return hex16(fnv1a(&f, 1, h));
}

fs::path occlusionPath(const DiskCache& disk, const ingest::SourceIdentity& source,
                       const DensityParams& density, const OcclusionParams& ao, std::size_t step) {
    char name[80];
    std::snprintf(name, sizeof name, "step%06zu.ao-%s.bin", step, ao.key().c_str());
    return disk.folder(source, density) / name;
}

std::optional<kernels::OcclusionGrid> loadOcclusion(const DiskCache& disk,
                                                    const ingest::SourceIdentity& source,
                                                    const DensityParams& density,
                                                    const OcclusionParams& ao, std::size_t step,
                                                    std::vector<std::string>* warnings) {
    const fs::path path = occlusionPath(disk, source, density, ao, step);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return std::nullopt;
    try {
        const std::string bytes = readEntry(path, EntryKind::Occlusion).payload;
        ByteReader r{bytes};
        if (r.get<std::uint32_t>() != kVersion) throw plume::Error("another format version");
        ByteWriter key;
        putKey(key, source, density, ao, step);
        if (bytes.compare(r.at, key.bytes.size(), key.bytes) != 0)
            throw plume::Error("computed for another source, step or parameters");
        r.at += key.bytes.size();
        kernels::OcclusionGrid g;
        g.frame.origin = r.get<std::array<double, 3>>();
        g.frame.voxelSize = r.get<double>();
        g.computedVoxels = r.get<std::uint64_t>();
        const auto blocks = r.get<std::uint64_t>();
        r.getAll(g.origins, blocks);
        r.getAll(g.values, blocks * kernels::OcclusionGrid::kVoxels);
        if (r.at != bytes.size()) throw plume::Error("trailing bytes");
        return g;
    } catch (const std::exception& e) {
        if (warnings)
            warnings->push_back(path.string() +
                                ": unusable AO cache entry, recomputing: " + e.what());
        return std::nullopt;
    }
}

std::size_t storeOcclusion(const DiskCache& disk, const ingest::SourceIdentity& source,
                           const DensityParams& density, const OcclusionParams& ao,
                           std::size_t step, const kernels::OcclusionGrid& grid) {
    ByteWriter w;
    w.put(kVersion);
    putKey(w, source, density, ao, step);
    w.put(grid.frame.origin), w.put(grid.frame.voxelSize);
    w.put(std::uint64_t(grid.computedVoxels));
    w.put(std::uint64_t(grid.origins.size()));
    w.putAll(grid.origins);
    w.putAll(grid.values);
    const std::string meta = disk.entryMeta(source, density, step, "ambient occlusion " + ao.key());
    return writeEntry(occlusionPath(disk, source, density, ao, step), EntryKind::Occlusion, w.bytes,
                      meta);
}

}  // namespace plume::cache
