// SPDX-License-Identifier: MIT
// The bake knobs every command that bakes shares (bake, render, play, view): kernel width,
// radius, voxel size, seeding region, backend, cache folder.
#pragma once
#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "plume/cache/DiskCache.h"
#include "plume/ingest/BakePlan.h"
#include "plume/kernels/Bake.h"

namespace plume::cli {

struct BakeFlags {
    double k = 12.0;
    std::optional<double> radius;
    std::string voxel, seedVolume, backend = "auto", cache;

    void add(CLI::App& command);
    /// Throws plume::Error for a malformed --voxel or --seed-volume.
    ingest::BakePlanOptions planOptions() const;
    kernels::Backend backendChoice() const { return kernels::parseBackend(backend); }
    /// FILE, or for `--demo NAME` the demo's file in the cache folder (written on first use).
    /// Throws plume::Error unless exactly one of them is given.
    std::string inputPath(const std::string& file, const std::string& demo) const;
    std::filesystem::path cacheRoot() const {
        return cache.empty() ? cache::DiskCache::defaultRoot() : std::filesystem::path(cache);
    }
};

}  // namespace plume::cli
