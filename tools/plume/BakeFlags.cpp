// SPDX-License-Identifier: MIT
#include "BakeFlags.h"

#include "Commands.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "plume/Error.h"
#include "plume/demo/Demo.h"

namespace plume::cli {

void BakeFlags::add(CLI::App& cmd) {
    cmd.add_option("--k", k, "Kernel width factor: r = k * r0 (the paper's rule)")
        ->capture_default_str();
    cmd.add_option("--radius", radius, "Kernel radius in world units (overrides the rule)");
    cmd.add_option("--voxel", voxel, "Voxel size: world units, or r/N (default: r/4)");
    cmd.add_option("--seed-volume", seedVolume,
                   "Seeding region for the radius rule: a volume, box:x0,y0,z0,x1,y1,z1 or "
                   "sphere:cx,cy,cz,r (default: the file's record, else the first step's box)");
    cmd.add_option("--backend", backend, "auto, opencl, tbb or reference")->capture_default_str();
    cmd.add_option("--cache", cache, "Cache folder (default: $XDG_CACHE_HOME/plume)");
    cmd.add_option("--max-grid", maxGrid,
                   "Refuse bakes whose grid may exceed this, estimated before baking (default: "
                   "half the RAM), e.g. 8GiB");
    cmd.add_option("--volume-format", volumeFormat,
                   "How the density is kept: u16 (compact 16-bit bricks, the playback form), u8, "
                   "f32, or vdb "
                   "(OpenVDB grids: the exchange form, with a baked gradient on request)")
        ->check(CLI::IsMember({"u16", "u8", "f32", "vdb"}))
        ->capture_default_str();
}

std::optional<cache::TexelFormat> BakeFlags::bricks() const {
    if (volumeFormat == "u16") return cache::TexelFormat::U16;
    if (volumeFormat == "u8") return cache::TexelFormat::U8;
    if (volumeFormat == "f32") return cache::TexelFormat::F32;
    if (volumeFormat == "vdb") return std::nullopt;
    throw plume::UsageError("--volume-format '" + volumeFormat + "': expected u16, u8, f32 or vdb");
}

void BakeFlags::checkGradient(bool gradient) const {
    // The cache's rule (ProductRequest::problem), said as a malformed command line.
    if (const auto why = cache::ProductRequest{.gradient = gradient, .bricks = bricks()}.problem())
        throw plume::UsageError("--gradient with --volume-format " + volumeFormat + ": " + *why);
}

ingest::BakePlanOptions BakeFlags::planOptions(std::size_t memoryBudget) const {
    ingest::BakePlanOptions po;
    po.k = k;
    po.radius = radius;
    if (!seedVolume.empty()) po.seedRegion = ingest::SeedRegion::parse(seedVolume);
    auto number = [&](const std::string& text) {
        // strtod, not stod: a denormal or an overflow is a number (refused later with its value).
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const std::size_t used = std::size_t(end - text.c_str());
        if (text.empty() || used != text.size() ||
            std::isspace(static_cast<unsigned char>(text[0])))
            throw plume::UsageError("--voxel '" + voxel + "': expected r/N or a size");
        return v;
    };
    if (voxel.rfind("r/", 0) == 0) {
        po.voxelsPerRadius = number(voxel.substr(2));
        if (!(po.voxelsPerRadius > 0))
            throw plume::Error("--voxel '" + voxel + "': N must be positive");
    } else if (!voxel.empty()) {
        po.voxelSize = number(voxel);
    }
    po.maxGridBytes = maxGrid.empty() ? double(ingest::halfThePhysicalMemory())
                                      : double(byteSizeFlag("--max-grid", maxGrid));
    if (!(po.maxGridBytes > 0)) throw plume::Error("--max-grid must be more than 0 bytes");
    if (memoryBudget > 0 && double(memoryBudget) < po.maxGridBytes) {
        po.maxGridBytes = double(memoryBudget);  // a step must fit the budget anyway
        po.limitFlag = "--memory";
    }
    return po;
}

namespace {

bool demoFileIsCurrent(const std::filesystem::path& path) {
    try {
        for (const auto& [name, value] : ingest::Dataset::open(path).properties())
            if (name == "PlumeFrame") return true;
    } catch (const std::exception&) {
    }
    return false;
}

}  // namespace

std::string BakeFlags::inputPath(const std::string& file, const std::string& demo,
                                 std::FILE* say) const {
    if (file.empty() == demo.empty())
        throw plume::UsageError("give a FILE or --demo NAME (not both)");
    if (demo.empty()) return file;
    const std::filesystem::path dir = cacheRoot() / "demo-files";
    const std::filesystem::path path = dir / (demo + ".h5part");
    // A demo file written by an older plume lacks the view it carries now (issue 19), and one a
    // killed first run left does not open: both are written again (the file is ours, in the cache).
    const bool present = std::filesystem::exists(path);
    if (!present || !demoFileIsCurrent(path)) {
        std::fprintf(say, "%s the %s demo to %s\n",
                     present ? "rewriting (older or unreadable)" : "writing", demo.c_str(),
                     path.string().c_str());
        demo::writeDemo(demo, {}, dir);
    }
    return path.string();
}

}  // namespace plume::cli
