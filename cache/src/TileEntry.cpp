// SPDX-License-Identifier: MIT
// The tiles of a step baked across processes (DiskCache.h): payload = block count, gradient flag,
// active voxels, maximum, then the origins, densities and gradients as the kernels hold them;
// meta = the source key, the step, the tile and the density parameters.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "AtomicFile.h"
#include "BinaryEntry.h"
#include "plume/Version.h"
#include "plume/cache/DiskCache.h"

namespace plume::cache {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json tileMeta(const ingest::SourceIdentity& source, const DensityParams& params, std::size_t step,
              std::size_t k, std::size_t of) {
    return json{{"source", source.key()},
                {"step", step},
                {"tile", k},
                {"of", of},
                {"radius", params.radius},
                {"voxelSize", params.voxelSize},
                {"frameOrigin", params.frameOrigin},
                {"version", plume::versionString()}};
}

char* stepPrefix(char (&name)[64], std::size_t step) {
    std::snprintf(name, sizeof name, "step%06zu.part-", step);
    return name;
}

}  // namespace

fs::path DiskCache::tilePath(const ingest::SourceIdentity& source, const DensityParams& params,
                             std::size_t step, std::size_t k, std::size_t of) const {
    char name[64];
    std::snprintf(name, sizeof name, "step%06zu.part-%zu-of-%zu.tile", step, k, of);
    return folder(source, params) / "tiles" / name;
}

std::size_t DiskCache::storeTile(const ingest::SourceIdentity& source, const DensityParams& params,
                                 std::size_t step, std::size_t k, std::size_t of,
                                 const kernels::KdeBlocks& b) {
    const fs::path path = tilePath(source, params, step, k, of);
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);  // else writeEntry names the failure
    openFolder(source, path.parent_path().parent_path(), true);
    ByteWriter w;
    w.put(std::uint64_t(b.blockCount()));
    w.put(std::uint8_t(b.gradient.empty() ? 0 : 1));
    w.put(std::uint64_t(b.activeVoxels));
    w.put(b.maxDensity);
    w.putAll(b.origins);
    w.putAll(b.density);
    w.putAll(b.gradient);
    return writeEntry(path, EntryKind::Tile, w.bytes, tileMeta(source, params, step, k, of).dump());
}

kernels::KdeBlocks DiskCache::loadTile(const ingest::SourceIdentity& source,
                                       const DensityParams& params, std::size_t step, std::size_t k,
                                       std::size_t of) const {
    const fs::path path = tilePath(source, params, step, k, of);
    try {
        const EntryBytes e = readEntry(path, EntryKind::Tile);
        if (json::parse(e.meta) != tileMeta(source, params, step, k, of))
            throw plume::Error("it is another bake's tile (source, step or parameters differ)");
        ByteReader r{e.payload};
        kernels::KdeBlocks b;
        const auto n = r.get<std::uint64_t>();
        const bool gradient = r.get<std::uint8_t>() != 0;
        b.activeVoxels = std::size_t(r.get<std::uint64_t>());
        b.maxDensity = r.get<double>();
        constexpr std::uint64_t V = kernels::KdeBlocks::kVoxels;
        r.getAll(b.origins, n);
        r.getAll(b.density, n * V);
        if (gradient) r.getAll(b.gradient, 3 * n * V);
        if (r.at != e.payload.size()) throw plume::Error("it has bytes after its blocks");
        return b;
    } catch (const json::exception&) {
        throw plume::Error(path.string() + ": its metadata is not a tile's");
    } catch (const plume::Error& e) {
        throw plume::Error(path.string() + ": " + e.what());
    }
}

void DiskCache::removeTiles(const ingest::SourceIdentity& source, const DensityParams& params,
                            std::size_t step) const {
    const fs::path dir = folder(source, params) / "tiles";
    char prefix[64];
    stepPrefix(prefix, step);
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().filename().string().starts_with(prefix)) fs::remove(it->path(), ec);
    fs::remove(dir, ec);  // only when empty: other steps' tiles stay
}

}  // namespace plume::cache
