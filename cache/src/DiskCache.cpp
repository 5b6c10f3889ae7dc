// SPDX-License-Identifier: MIT
// The only translation unit of the cache that sees OpenVDB: entries are .vdb files.
#include "plume/cache/DiskCache.h"

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "AtomicFile.h"
#include "plume/Error.h"
#include "plume/Hash.h"
#include "plume/kernels/VdbGrids.h"

namespace plume::cache {

namespace fs = std::filesystem;

namespace {

std::string paramsKey(const DensityParams& p) {
    const double values[5] = {p.radius, p.voxelSize, p.frameOrigin[0], p.frameOrigin[1], p.frameOrigin[2]};
    return hex16(fnv1a(values, sizeof values));  // bit-exact: any change is another entry
}

template <class GridT>
typename GridT::Ptr readGrid(const fs::path& path, const char* name) {
    // The whole file in one read, then parsed from memory: io::File's own stream reads leaf by
    // leaf in small pieces (a syscall each), which cost ~15 % of a streamed step's load.
    std::string bytes;
    {
        std::ifstream file(path, std::ios::binary | std::ios::ate);
        if (!file) throw plume::Error("cannot open the file");
        bytes.resize(std::size_t(file.tellg()));
        file.seekg(0);
        if (!file.read(bytes.data(), std::streamsize(bytes.size()))) throw plume::Error("cannot read the file");
    }
    std::istringstream in(std::move(bytes), std::ios::binary);
    openvdb::io::Stream stream(in, false);
    openvdb::GridBase::Ptr base;
    for (const auto& g : *stream.getGrids())
        if (g && g->getName() == name) base = g;
    if (!base) throw plume::Error(std::string("no grid named '") + name + "'");
    auto grid = openvdb::gridPtrCast<GridT>(base);
    if (!grid) throw plume::Error(std::string("grid '") + name + "' has the wrong value type");
    return grid;
}

template <class GridT>
void checkEntry(const GridT& grid, const ingest::SourceIdentity& source, const DensityParams& params,
                std::size_t step) {
    const auto meta = kernels::metadataOf(grid);
    if (meta.source != source.key()) throw plume::Error("baked from another source (" + meta.source + ")");
    if (meta.step != std::int64_t(step))
        throw plume::Error("holds step " + std::to_string(meta.step) + ", not " + std::to_string(step));
    const auto frame = kernels::frameOf(grid);
    if (meta.radius != params.radius || meta.voxelSize != params.voxelSize ||
        frame.voxelSize != params.voxelSize || frame.origin != params.frameOrigin)
        throw plume::Error("baked with other parameters (radius, voxel size or frame)");
    kernels::verifyChecksum(grid);
}

void writeGrid(const fs::path& target, const openvdb::GridBase::Ptr& grid) {
    publishAtomically(target, [&](const fs::path& tmp) {
        openvdb::io::File file(tmp.string());
        file.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
        grid->addStatsMetadata();  // bounding box and voxel count, shown by vdb_print & co.
        openvdb::GridPtrVec grids{grid};
        file.write(grids);
        file.close();
    });
}

}  // namespace

const char* productName(Product p) noexcept { return p == Product::Density ? "density" : "gradient"; }

std::optional<double> BakeIndex::allStepsMax() const {
    if (stepCount == 0 || maxDensity.size() < stepCount) return std::nullopt;
    return seenMax();
}

double BakeIndex::seenMax() const {
    double m = 0;
    for (const auto& [step, v] : maxDensity) m = std::max(m, v);
    return m;
}

DiskCache::DiskCache(fs::path root) : mRoot(std::move(root)) {}

fs::path DiskCache::defaultRoot() {
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return fs::path(x) / "plume";
    if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".cache" / "plume";
    return fs::temp_directory_path() / "plume-cache";
}

fs::path DiskCache::folder(const ingest::SourceIdentity& source, const DensityParams& params) const {
    const std::string key = source.key();
    return mRoot / ("src-" + hex16(fnv1a(key.data(), key.size()))) / ("kde-" + paramsKey(params));
}

fs::path DiskCache::entryPath(const ingest::SourceIdentity& source, const DensityParams& params,
                              std::size_t step, Product product) const {
    char name[64];
    std::snprintf(name, sizeof name, "step%06zu.%s.vdb", step, productName(product));
    return folder(source, params) / name;
}

bool DiskCache::contains(const ingest::SourceIdentity& source, const DensityParams& params,
                         std::size_t step, Product product) const {
    std::error_code ec;
    return fs::is_regular_file(entryPath(source, params, step, product), ec);
}

std::optional<BakedStep> DiskCache::load(const ingest::SourceIdentity& source, const DensityParams& params,
                                         std::size_t step, bool gradient,
                                         std::vector<std::string>* warnings) const {
    const fs::path dPath = entryPath(source, params, step, Product::Density);
    const fs::path gPath = entryPath(source, params, step, Product::Gradient);
    std::error_code ec;
    if (!fs::is_regular_file(dPath, ec) || (gradient && !fs::is_regular_file(gPath, ec))) return std::nullopt;
    kernels::initializeOpenVdb();
    fs::path current = dPath;
    try {
        const auto density = readGrid<openvdb::FloatGrid>(dPath, "density");
        checkEntry(*density, source, params, step);
        openvdb::Vec3SGrid::Ptr grad;
        if (gradient) {
            current = gPath;
            grad = readGrid<openvdb::Vec3SGrid>(gPath, "gradient");
            checkEntry(*grad, source, params, step);
        }
        BakedStep out;
        out.blocks = kernels::fromGrids(*density, grad.get());
        out.frame = kernels::frameOf(*density);
        out.meta = kernels::metadataOf(*density);
        out.hasGradient = gradient;
        return out;
    } catch (const std::exception& e) {
        if (warnings) warnings->push_back(current.string() + ": unusable cache entry, rebaking: " + e.what());
        return std::nullopt;
    }
}

std::size_t DiskCache::store(const ingest::SourceIdentity& source, const DensityParams& params,
                             std::size_t stepCount, const BakedStep& step, bool writeDensity) {
    const std::size_t index = std::size_t(step.meta.step);
    std::size_t bytes = 0;
    std::error_code ec;
    if (writeDensity) {
        const fs::path p = entryPath(source, params, index, Product::Density);
        writeGrid(p, kernels::toDensityGrid(step.blocks, step.frame, step.meta));
        bytes += std::size_t(fs::file_size(p, ec));
    }
    if (step.hasGradient) {
        const fs::path p = entryPath(source, params, index, Product::Gradient);
        writeGrid(p, kernels::toGradientGrid(step.blocks, step.frame, step.meta));
        bytes += std::size_t(fs::file_size(p, ec));
    }
    noteMax(source, params, stepCount, index, step.meta.maxDensity);
    return bytes;
}

BakeIndex DiskCache::index(const ingest::SourceIdentity& source, const DensityParams& params) const {
    BakeIndex out;
    const std::string text = readSmallFile(folder(source, params) / "index.json");
    if (text.empty()) return out;
    try {
        const auto j = nlohmann::json::parse(text);
        if (j.at("source").get<std::string>() != source.key()) return out;
        out.stepCount = j.at("stepCount").get<std::size_t>();
        for (const auto& [k, v] : j.at("maxDensity").items()) out.maxDensity[std::stoul(k)] = v.get<double>();
    } catch (const std::exception&) {
        return {};  // a damaged index is rebuilt as steps are baked again
    }
    return out;
}

void DiskCache::noteMax(const ingest::SourceIdentity& source, const DensityParams& params,
                        std::size_t stepCount, std::size_t step, double maxDensity) {
    const fs::path dir = folder(source, params);
    FileLock lock(dir / "index.lock");  // read-modify-write: another process may bake too
    BakeIndex idx = index(source, params);
    idx.stepCount = stepCount;
    idx.maxDensity[step] = maxDensity;
    nlohmann::json j;
    j["source"] = source.key();
    j["radius"] = params.radius;
    j["voxelSize"] = params.voxelSize;
    j["frameOrigin"] = params.frameOrigin;
    j["stepCount"] = idx.stepCount;
    auto& m = j["maxDensity"] = nlohmann::json::object();
    for (const auto& [s, v] : idx.maxDensity) m[std::to_string(s)] = v;
    if (const auto all = idx.allStepsMax()) j["allStepsMax"] = *all;
    const std::string text = j.dump(1);
    publishAtomically(dir / "index.json", [&](const fs::path& tmp) {
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f) throw plume::Error(std::string("cannot create: ") + std::strerror(errno));
        const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
        if (std::fclose(f) != 0 || !ok) throw plume::Error("short write");
    });
}

}  // namespace plume::cache
