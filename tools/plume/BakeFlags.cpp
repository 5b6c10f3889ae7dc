// SPDX-License-Identifier: MIT
#include "BakeFlags.h"

#include <cstdio>

#include "plume/Error.h"
#include "plume/demo/Demo.h"

namespace plume::cli {

void BakeFlags::add(CLI::App& cmd) {
    cmd.add_option("--k", k, "Kernel width factor: r = k * r0 (the paper's rule)")->capture_default_str();
    cmd.add_option("--radius", radius, "Kernel radius in world units (overrides the rule)");
    cmd.add_option("--voxel", voxel, "Voxel size: world units, or r/N (default: r/4)");
    cmd.add_option("--seed-volume", seedVolume,
                   "Seeding region for the radius rule: a volume, box:x0,y0,z0,x1,y1,z1 or "
                   "sphere:cx,cy,cz,r (default: the file's record, else the first step's box)");
    cmd.add_option("--backend", backend, "auto, opencl, tbb or reference")->capture_default_str();
    cmd.add_option("--cache", cache, "Cache folder (default: $XDG_CACHE_HOME/plume)");
}

ingest::BakePlanOptions BakeFlags::planOptions() const {
    ingest::BakePlanOptions po;
    po.k = k;
    po.radius = radius;
    if (!seedVolume.empty()) po.seedRegion = ingest::SeedRegion::parse(seedVolume);
    auto number = [&](const std::string& text) {
        std::size_t used = 0;
        double v = 0;
        try {
            v = std::stod(text, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != text.size()) throw plume::Error("--voxel '" + voxel + "': expected r/N or a size");
        return v;
    };
    if (voxel.rfind("r/", 0) == 0) {
        po.voxelsPerRadius = number(voxel.substr(2));
        if (!(po.voxelsPerRadius > 0)) throw plume::Error("--voxel '" + voxel + "': N must be positive");
    } else if (!voxel.empty()) {
        po.voxelSize = number(voxel);
    }
    return po;
}

std::string BakeFlags::inputPath(const std::string& file, const std::string& demo) const {
    if (file.empty() == demo.empty()) throw plume::Error("give a FILE or --demo NAME (not both)");
    if (demo.empty()) return file;
    const std::filesystem::path dir = cacheRoot() / "demo-files";
    const std::filesystem::path path = dir / (demo + ".h5part");
    if (!std::filesystem::exists(path)) {
        std::printf("writing the %s demo to %s\n", demo.c_str(), path.string().c_str());
        demo::writeDemo(demo, {}, dir);
    }
    return path.string();
}

}  // namespace plume::cli
