// SPDX-License-Identifier: MIT
// The only translation unit of the cache that sees OpenVDB: entries are .vdb files.
#include "plume/cache/DiskCache.h"

#include <fcntl.h>
#include <openvdb/io/Archive.h>
#include <openvdb/io/Stream.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "AtomicFile.h"
#include "BinaryEntry.h"
#include "BrickEntry.h"
#include "plume/Error.h"
#include "plume/Hash.h"
#include "plume/Version.h"
#include "plume/cache/VdbGrids.h"

namespace plume::cache {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr auto kStaleTemporaryAge = std::chrono::seconds(60);
constexpr const char* kSourceRecord = "source.json";

std::string paramsKey(const DensityParams& p) {
    const double values[5] = {p.radius, p.voxelSize, p.frameOrigin[0], p.frameOrigin[1],
                              p.frameOrigin[2]};
    return hex16(fnv1a(values, sizeof values));  // bit-exact: any change is another entry
}

EntryKind kindOf(Product p) {
    return p == Product::Density ? EntryKind::Density : EntryKind::Gradient;
}

/// The bytes io::File would write (seekable: grid offsets filled in), but into memory, so the
/// envelope can checksum them and one checked write publishes them.
class MemoryArchive : public openvdb::io::Archive {
  public:
    std::string serialise(const openvdb::GridBase::Ptr& grid) const {
        std::ostringstream out(std::ios::binary);
        openvdb::GridCPtrVec grids{grid};
        Archive::write(out, grids, /*seekable=*/true);
        if (!out) throw plume::Error("OpenVDB could not serialise the grid");
        return std::move(out).str();
    }
};

template <class GridT>
typename GridT::Ptr parseGrid(std::string payload, const char* name) {
    std::istringstream in(std::move(payload), std::ios::binary);
    openvdb::io::Stream stream(in, false);
    openvdb::GridBase::Ptr base;
    for (const auto& g : *stream.getGrids())
        if (g && g->getName() == name) base = g;
    if (!base) throw plume::Error(std::string("no grid named '") + name + "'");
    auto grid = openvdb::gridPtrCast<GridT>(base);
    if (!grid) throw plume::Error(std::string("grid '") + name + "' has the wrong value type");
    return grid;
}

json metaRecord(const ingest::SourceIdentity& source, const DensityParams& params, std::size_t step,
                const std::string& product) {
    return json{{"product", product},
                {"source", source.key()},
                {"step", step},
                {"radius", params.radius},
                {"voxelSize", params.voxelSize},
                {"frameOrigin", params.frameOrigin},
                {"version", plume::versionString()}};
}

/// The key an entry's meta record must match before its payload is parsed.
void checkMeta(const json& m, const ingest::SourceIdentity& source, const DensityParams& params,
               std::size_t step) {
    const std::string key = m.at("source").get<std::string>();
    if (key != source.key()) throw plume::Error("baked from another source (" + capped(key) + ")");
    const auto s = m.at("step").get<std::int64_t>();
    if (s != std::int64_t(step))
        throw plume::Error("holds step " + std::to_string(s) + ", not " + std::to_string(step));
    if (m.at("radius").get<double>() != params.radius ||
        m.at("voxelSize").get<double>() != params.voxelSize ||
        m.at("frameOrigin").get<std::array<double, 3>>() != params.frameOrigin)
        throw plume::Error("baked with other parameters (radius, voxel size or frame)");
}

template <class GridT>
typename GridT::Ptr readGrid(const fs::path& path, Product product,
                             const ingest::SourceIdentity& source, const DensityParams& params,
                             std::size_t step, json* metaOut) {
    EntryBytes e = readEntry(path, kindOf(product));  // every byte verified before OpenVDB sees one
    json meta;
    try {
        meta = json::parse(e.meta);
    } catch (const json::exception&) {
        throw plume::Error("its metadata is not JSON");
    }
    checkMeta(meta, source, params, step);
    auto grid = parseGrid<GridT>(std::move(e.payload), productName(product));
    // The grid's own metadata must say the same as the envelope (written together).
    const auto gm = metadataOf(*grid);
    const auto frame = frameOf(*grid);
    if (gm.step != std::int64_t(step) || frame.voxelSize != params.voxelSize ||
        frame.origin != params.frameOrigin)
        throw plume::Error("its grid does not match its envelope");
    if (metaOut) *metaOut = std::move(meta);
    return grid;
}

/// Why a member recorded as `m` does not match `file` now ("" when it does).
std::string memberMismatch(const json& m, const std::string& file) {
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0) return capped(file) + " is gone";
    const std::int64_t mtime = std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
    if (std::uint64_t(st.st_size) != m.at("size").get<std::uint64_t>() ||
        mtime != m.at("mtimeNs").get<std::int64_t>())
        return capped(file) + " changed since it was baked";
    return {};
}

/// Why the source recorded in `record` no longer matches its files ("" when it does). A source
/// seen through several paths (mounts, machines) is current when its members match below any
/// one of them; the reason given is the first path's.
std::string orphanReason(const json& record) {
    try {
        if (!record.contains("seen"))  // keyed by its absolute path: never served now
            return "keyed by an older Plume (by path): its entries are not served";
        std::string first;
        for (const auto& where : record.at("seen")) {
            const fs::path base = where.at("base").get<std::string>();
            std::string reason;
            for (const auto& m : record.at("members")) {
                reason = memberMismatch(m, (base / m.at("name").get<std::string>()).string());
                if (!reason.empty()) break;
            }
            if (reason.empty()) return {};
            if (first.empty()) first = reason;
        }
        return first.empty() ? "its source record names no path" : first;
    } catch (const json::exception&) {
        return "its source record is damaged";
    }
}

/// The record of a source as first baked here, seen at `source.path`.
json sourceRecord(const ingest::SourceIdentity& source) {
    json members = json::array();
    for (const ingest::SourceMember& m : source.members)
        members.push_back({{"name", ingest::nameBelow(m.path, source.base)},
                           {"size", m.size},
                           {"mtimeNs", m.mtimeNs}});
    return json{{"key", source.key()},
                {"path", source.path},
                {"seen", json::array({json{{"path", source.path}, {"base", source.base}}})},
                {"layout", source.layout},
                {"members", members}};
}

/// Adds `source.path` to the paths `record` was seen at; false when it is there already.
bool addSeenPath(json& record, const ingest::SourceIdentity& source) {
    json& seen = record["seen"];
    if (!seen.is_array()) seen = json::array();
    for (const auto& w : seen)
        if (w.value("path", std::string()) == source.path) return false;
    seen.push_back({{"path", source.path}, {"base", source.base}});
    return true;
}

std::uintmax_t folderBytes(const fs::path& dir) {
    std::uintmax_t bytes = 0;
    std::error_code ec;
    for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code e2;
        if (it->is_regular_file(e2)) bytes += it->file_size(e2);
    }
    return bytes;
}

}  // namespace

const char* productName(Product p) noexcept {
    return p == Product::Density ? "density" : "gradient";
}

std::optional<double> BakeIndex::allStepsMax() const {
    if (stepCount == 0 || maxDensity.size() < stepCount) return std::nullopt;
    return seenMax();
}

double BakeIndex::seenMax() const {
    double m = 0;
    for (const auto& [step, v] : maxDensity) m = std::max(m, v);
    return m;
}

struct DiskCache::State {
    std::mutex mutex;
    std::set<fs::path> cleaned;   // kde-* folders whose stale temporaries were removed
    std::set<fs::path> recorded;  // src-* folders whose source record is written or touched
    std::atomic<bool> writesFailed{false};
    bool warned = false;
};

DiskCache::DiskCache(fs::path root) : mRoot(std::move(root)), mState(std::make_unique<State>()) {}
DiskCache::~DiskCache() = default;

fs::path DiskCache::defaultRoot() {
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return fs::path(x) / "plume";
    if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".cache" / "plume";
    return fs::temp_directory_path() / "plume-cache";
}

fs::path DiskCache::folder(const ingest::SourceIdentity& source,
                           const DensityParams& params) const {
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

void DiskCache::openFolder(const ingest::SourceIdentity& source, const fs::path& dir,
                           bool writing) const {
    const fs::path src = dir.parent_path(), path = src / kSourceRecord;
    bool clean = false, known = false;
    {
        std::lock_guard lock(mState->mutex);
        clean = mState->cleaned.insert(dir).second;
        known = mState->recorded.count(src) > 0;
    }
    std::error_code ec;
    if (clean && fs::is_directory(dir, ec)) removeStaleTemporaries(dir, kStaleTemporaryAge);
    if (known) return;
    // The source record: what `plume cache --list` names and `--prune` checks; its mtime is the
    // source's last use. A source seen through a new path (another mount of a shared cache's
    // data) adds that path, so that --prune --orphaned judges it by every path it was used at.
    if (fs::exists(path, ec)) {
        try {
            if (const std::optional<std::string> text = readWholeFile(path)) {
                json record = json::parse(*text);
                if (record.contains("seen") && addSeenPath(record, source))
                    publishAtomically(path, {record.dump(1)});
            }
        } catch (const std::exception&) {
            // best effort: a damaged record is --list's business, a read-only cache is fine
        }
        (void)::utimensat(AT_FDCWD, path.c_str(), nullptr, 0);
        std::lock_guard lock(mState->mutex);
        mState->recorded.insert(src);
        return;
    }
    if (!writing) return;
    try {
        publishAtomically(path, {sourceRecord(source).dump(1)});
        std::lock_guard lock(mState->mutex);
        mState->recorded.insert(src);
    } catch (const CacheWriteError&) {
        // the entry's own write reports the failure
    }
}

std::optional<BakedStep> DiskCache::load(const ingest::SourceIdentity& source,
                                         const DensityParams& params, std::size_t step,
                                         bool gradient, std::vector<std::string>* warnings) const {
    const fs::path dPath = entryPath(source, params, step, Product::Density);
    const fs::path gPath = entryPath(source, params, step, Product::Gradient);
    openFolder(source, dPath.parent_path(), false);
    std::error_code ec;
    if (!fs::is_regular_file(dPath, ec) || (gradient && !fs::is_regular_file(gPath, ec)))
        return std::nullopt;
    initializeOpenVdb();
    fs::path current = dPath;
    try {
        json meta;
        const auto density =
            readGrid<openvdb::FloatGrid>(dPath, Product::Density, source, params, step, &meta);
        openvdb::Vec3SGrid::Ptr grad;
        if (gradient) {
            current = gPath;
            grad = readGrid<openvdb::Vec3SGrid>(gPath, Product::Gradient, source, params, step,
                                                nullptr);
        }
        BakedStep out;
        out.blocks = fromGrids(*density, grad.get());
        out.frame = frameOf(*density);
        out.meta = metadataOf(*density);
        out.hasGradient = gradient;
        return out;
    } catch (const std::exception& e) {
        if (warnings)
            warnings->push_back(current.string() + ": unusable cache entry, rebaking: " + e.what());
        return std::nullopt;
    }
}

std::size_t DiskCache::store(const ingest::SourceIdentity& source, const DensityParams& params,
                             std::size_t stepCount, const BakedStep& step, bool writeDensity) {
    const std::size_t index = std::size_t(step.meta.step);
    openFolder(source, folder(source, params), true);
    initializeOpenVdb();
    const MemoryArchive archive = [] {
        MemoryArchive a;
        a.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
        return a;
    }();
    std::size_t bytes = 0;
    auto write = [&](Product product, const openvdb::GridBase::Ptr& grid) {
        grid->addStatsMetadata();  // bounding box and voxel count, shown by vdb_print & co.
        const std::string payload = archive.serialise(grid);
        json meta = metaRecord(source, params, index, productName(product));
        meta["stepCount"] = stepCount;
        meta["maxDensity"] = step.meta.maxDensity;
        meta["time"] = step.meta.time;
        const std::string metaText = meta.dump();
        bytes += writeEntry(entryPath(source, params, index, product), kindOf(product), payload,
                            metaText);
    };
    // The gradient first: the density entry is what the index counts, so a step is in the index
    // only once everything asked of it is on disk.
    if (step.hasGradient)
        write(Product::Gradient, toGradientGrid(step.blocks, step.frame, step.meta));
    if (writeDensity) write(Product::Density, toDensityGrid(step.blocks, step.frame, step.meta));
    return bytes;
}

fs::path DiskCache::bricksPath(const ingest::SourceIdentity& source, const DensityParams& params,
                               std::size_t step, TexelFormat format) const {
    char name[64];
    std::snprintf(name, sizeof name, "step%06zu.bricks-%s.bin", step, texelFormatName(format));
    return folder(source, params) / name;
}

std::optional<BakedStep> DiskCache::loadBricks(const ingest::SourceIdentity& source,
                                               const DensityParams& params, std::size_t step,
                                               TexelFormat format,
                                               std::vector<std::string>* warnings) const {
    const fs::path path = bricksPath(source, params, step, format);
    openFolder(source, path.parent_path(), false);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return std::nullopt;
    try {
        const EntryBytes e = readEntry(path, EntryKind::Bricks);  // every byte verified first
        json m;
        try {
            m = json::parse(e.meta);
        } catch (const json::exception&) {
            throw plume::Error("its metadata is not JSON");
        }
        checkMeta(m, source, params, step);
        BakedStep out;
        out.bricks = parseBrickPayload(e.payload, format);
        if (out.bricks->voxelSize != params.voxelSize || out.bricks->origin != params.frameOrigin)
            throw plume::Error("its bricks do not match its envelope");
        out.frame = {params.frameOrigin, params.voxelSize};
        kernels::BakeMetadata& md = out.meta;
        md.step = std::int64_t(step);
        md.time = m.at("time").get<double>();
        md.radius = params.radius;
        md.k = m.at("k").get<double>();
        md.voxelSize = params.voxelSize;
        md.maxDensity = m.at("maxDensity").get<double>();
        md.particles = m.at("particles").get<std::uint64_t>();
        md.version = m.at("version").get<std::string>();
        md.source = m.at("source").get<std::string>();
        return out;
    } catch (const std::exception& e) {
        if (warnings)
            warnings->push_back(path.string() + ": unusable cache entry, rebaking: " + e.what());
        return std::nullopt;
    }
}

std::size_t DiskCache::storeBricks(const ingest::SourceIdentity& source,
                                   const DensityParams& params, std::size_t stepCount,
                                   const BakedStep& step) {
    if (!step.bricks) throw plume::Error("storeBricks: the step holds no bricks");
    const std::size_t index = std::size_t(step.meta.step);
    openFolder(source, folder(source, params), true);
    const TexelFormat format = step.bricks->format;
    json meta = metaRecord(source, params, index, std::string("bricks-") + texelFormatName(format));
    meta["stepCount"] = stepCount;
    meta["maxDensity"] = step.meta.maxDensity;
    meta["time"] = step.meta.time;
    meta["k"] = step.meta.k;
    meta["particles"] = step.meta.particles;
    return writeEntry(bricksPath(source, params, index, format), EntryKind::Bricks,
                      brickPayload(*step.bricks), meta.dump());
}

namespace {

fs::path extentPath(const fs::path& sourceFolder, std::size_t step) {
    char name[64];
    std::snprintf(name, sizeof name, "extent-step%06zu.rec", step);
    return sourceFolder / name;
}

json boundsJson(const ingest::Bounds& b) {
    return {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z};
}

ingest::Bounds boundsOf(const json& j) {
    ingest::Bounds b;  // JSON has no infinity: an empty box is written as nulls
    if (j.at(0).is_null()) return b;
    b.lo = {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
    b.hi = {j.at(3).get<double>(), j.at(4).get<double>(), j.at(5).get<double>()};
    return b;
}

}  // namespace

std::optional<ingest::Extent> DiskCache::loadExtent(const ingest::SourceIdentity& source,
                                                    std::size_t step) const {
    const fs::path path = extentPath(folder(source, {}).parent_path(), step);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return std::nullopt;
    try {
        const EntryBytes e = readEntry(path, EntryKind::Extent);
        const json m = json::parse(e.meta), p = json::parse(e.payload);
        if (m.at("source").get<std::string>() != source.key() ||
            m.at("step").get<std::size_t>() != step ||
            m.at("version").get<std::string>() != plume::versionString())
            return std::nullopt;  // another source's, or an older reader's rule
        ingest::Extent x;
        x.full = boundsOf(p.at("full"));
        x.box = boundsOf(p.at("box"));
        x.count = p.at("count").get<std::size_t>();
        x.outliers = p.at("outliers").get<std::size_t>();
        x.outlierIds = p.at("outlierIds").get<std::vector<std::int64_t>>();
        x.idsFromFile = p.at("idsFromFile").get<bool>();
        return x;
    } catch (const std::exception&) {
        return std::nullopt;  // damaged: the plan reads the step again and rewrites it
    }
}

std::size_t DiskCache::storeExtent(const ingest::SourceIdentity& source, std::size_t step,
                                   const ingest::Extent& x) {
    const fs::path dir = folder(source, {});
    std::error_code ec;
    fs::create_directories(dir.parent_path(), ec);  // else writeEntry names the failure
    openFolder(source, dir, true);                  // the source record, as for every entry
    const json p = {{"full", boundsJson(x.full)}, {"box", boundsJson(x.box)},
                    {"count", x.count},           {"outliers", x.outliers},
                    {"outlierIds", x.outlierIds}, {"idsFromFile", x.idsFromFile}};
    const json m = {{"source", source.key()}, {"step", step}, {"version", plume::versionString()}};
    return writeEntry(extentPath(dir.parent_path(), step), EntryKind::Extent, p.dump(), m.dump());
}

std::size_t DiskCache::guardWrite(const std::function<std::size_t()>& write,
                                  std::vector<std::string>* warnings) const {
    if (mState->writesFailed.load()) return 0;
    try {
        return write();
    } catch (const CacheWriteError& e) {
        std::lock_guard lock(mState->mutex);
        mState->writesFailed = true;
        if (!mState->warned && warnings)
            warnings->push_back(
                std::string(e.what()) +
                "; the disk cache cannot be written: going on from memory, nothing more is stored");
        mState->warned = mState->warned || warnings;
        return 0;
    }
}

bool DiskCache::writesFailed() const noexcept {
    return mState->writesFailed.load();
}

std::string DiskCache::entryMeta(const ingest::SourceIdentity& source, const DensityParams& params,
                                 std::size_t step, const std::string& product) const {
    openFolder(source, folder(source, params), true);
    return metaRecord(source, params, step, product).dump();
}

BakeIndex DiskCache::index(const ingest::SourceIdentity& source,
                           const DensityParams& params) const {
    BakeIndex out;
    const fs::path dir = folder(source, params);
    const std::string key = source.key();
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        unsigned long step = 0;
        char rest[32] = {};
        if (std::sscanf(name.c_str(), "step%lu.%31s", &step, rest) != 2) continue;
        const bool vdb = std::strcmp(rest, "density.vdb") == 0;
        if (!vdb && !(std::strncmp(rest, "bricks-", 7) == 0 && std::strstr(rest, ".bin") &&
                      !isTemporaryName(name)))
            continue;
        try {  // an entry that fails here is rebaked when loaded; it just does not count yet
            const json m = json::parse(
                readEntryMeta(it->path(), vdb ? EntryKind::Density : EntryKind::Bricks));
            if (m.at("source").get<std::string>() != key ||
                m.at("step").get<unsigned long>() != step)
                continue;
            out.maxDensity[step] = m.at("maxDensity").get<double>();
            out.stepCount = std::max(out.stepCount, m.at("stepCount").get<std::size_t>());
        } catch (const std::exception&) {
        }
    }
    return out;
}

std::vector<CacheSourceSummary> DiskCache::list() const {
    std::vector<CacheSourceSummary> out;
    std::error_code ec;
    for (fs::directory_iterator it(mRoot, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        std::error_code e1;
        if (!name.starts_with("src-") || !it->is_directory(e1)) continue;
        CacheSourceSummary s;
        s.folder = it->path();
        s.path = "(unknown: no source record)";
        std::error_code e2;
        if (const auto text = [&]() -> std::optional<std::string> {
                try {
                    return readWholeFile(s.folder / kSourceRecord);
                } catch (const std::exception&) {
                    return std::nullopt;
                }
            }()) {
            try {
                const json r = json::parse(*text);
                s.path = r.at("path").get<std::string>();
                s.paths.push_back(s.path);
                if (r.contains("seen"))
                    for (const auto& w : r.at("seen"))
                        if (const std::string p = w.value("path", std::string()); p != s.path)
                            s.paths.push_back(p);
                s.layout = r.value("layout", std::string());
                s.orphanReason = orphanReason(r);
            } catch (const json::exception&) {
                s.orphanReason = "its source record is damaged";
            }
            const auto t = fs::last_write_time(s.folder / kSourceRecord, e2);
            if (!e2)
                s.lastUsed = std::chrono::time_point_cast<std::chrono::system_clock::duration>(
                    t - fs::file_time_type::clock::now() + std::chrono::system_clock::now());
        } else {
            s.orphanReason = "no source record (written by an older Plume)";
        }
        s.orphaned = !s.orphanReason.empty();
        std::set<unsigned long> steps;
        for (fs::directory_iterator p(s.folder, e2), pend; !e2 && p != pend; p.increment(e2)) {
            std::error_code e4;
            if (!p->is_directory(e4)) continue;
            ++s.parameterSets;
            std::error_code e3;
            for (fs::directory_iterator f(p->path(), e3), fend; !e3 && f != fend; f.increment(e3)) {
                const std::string fname = f->path().filename().string();
                unsigned long step = 0;
                char rest[64] = {};
                if (isTemporaryName(fname) ||
                    std::sscanf(fname.c_str(), "step%lu.%63s", &step, rest) != 2)
                    continue;
                steps.insert(step);
                std::string product = rest;
                if (product.rfind("bricks-", 0) == 0)
                    product = product.substr(7, product.find('.') - 7) + " bricks";
                else
                    product = product.substr(0, product.find_first_of(".-"));
                if (product == "ao") product = "ambient occlusion";
                ++s.products[product];
            }
        }
        s.steps = steps.size();
        s.bytes = folderBytes(s.folder);
        out.push_back(std::move(s));
    }
    std::sort(out.begin(), out.end(),
              [](const auto& a, const auto& b) { return a.lastUsed > b.lastUsed; });
    return out;
}

CachePruneReport DiskCache::prune(const CachePruneOptions& options) {
    CachePruneReport report;
    std::vector<CacheSourceSummary> sources = list();  // newest use first
    std::optional<std::string> wanted;
    if (options.source) {
        std::error_code ec;
        const fs::path canon = fs::weakly_canonical(*options.source, ec);
        wanted = (ec ? fs::absolute(*options.source) : canon).string();
    }
    const auto now = std::chrono::system_clock::now();
    std::uintmax_t kept = 0;
    for (CacheSourceSummary& s : sources) {
        const bool named =
            wanted && std::find(s.paths.begin(), s.paths.end(), *wanted) != s.paths.end();
        bool remove = (options.orphaned && s.orphaned) || named ||
                      (options.olderThan && now - s.lastUsed > *options.olderThan);
        if (!remove && options.maxBytes && kept + s.bytes > *options.maxBytes) remove = true;
        if (!remove) {
            kept += s.bytes;
            continue;
        }
        report.bytesFreed += s.bytes;
        if (!options.dryRun) {
            std::error_code ec;
            fs::remove_all(s.folder, ec);
            if (ec) throw plume::Error(s.folder.string() + ": cannot remove: " + ec.message());
        }
        report.removed.push_back(std::move(s));
    }
    // Temporaries of killed writers and the files of older versions, in what is left.
    std::vector<fs::path> folders{mRoot}, legacy;
    std::error_code ec;
    for (fs::recursive_directory_iterator it(mRoot, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code e2;
        const std::string name = it->path().filename().string();
        if (it->is_directory(e2))
            folders.push_back(it->path());
        else if (name == "index.json" || name == "index.lock")
            legacy.push_back(it->path());
    }
    if (!options.dryRun) {
        for (const fs::path& f : folders)
            report.temporaries += removeStaleTemporaries(f, kStaleTemporaryAge);
        for (const fs::path& f : legacy) report.legacy += fs::remove(f, ec);
    }
    return report;
}

}  // namespace plume::cache
