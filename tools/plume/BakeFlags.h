// SPDX-License-Identifier: MIT
// The bake knobs every command that bakes shares (bake, render, play, view): kernel width,
// radius, voxel size, seeding region, backend, cache folder.
#pragma once
#include <CLI/CLI.hpp>

#include <cstdio>
#include <optional>
#include <string>

#include "plume/cache/DiskCache.h"
#include "plume/cache/Workspace.h"
#include "plume/ingest/BakePlan.h"
#include "plume/kernels/Bake.h"

namespace plume::cli {

struct BakeFlags {
    double k = 12.0;
    std::optional<double> radius;
    std::string voxel, seedVolume, backend = "auto", cache, maxGrid;
    std::string volumeFormat = "u16";

    /// --volume-format: the compact playback bricks' texels (u16, u8, f32), or nothing for the
    /// OpenVDB grids (vdb: the exchange form, and the only one that keeps a baked gradient).
    std::optional<cache::TexelFormat> bricks() const;
    /// Throws plume::UsageError when a baked gradient (--gradient) meets a brick form.
    void checkGradient(bool gradient) const;

    void add(CLI::App& command);
    /// Throws plume::UsageError for a malformed --voxel, --seed-volume or --max-grid.
    /// With a streaming cache's `memoryBudget` (play, view) the grid limit is the smaller of
    /// it and --max-grid, and its messages name --memory.
    ingest::BakePlanOptions planOptions(std::size_t memoryBudget = 0) const;
    kernels::Backend backendChoice() const { return kernels::parseBackend(backend); }
    /// FILE, or for `--demo NAME` the demo's file in the cache folder (written on first use).
    /// Throws plume::Error unless exactly one of them is given.
    /// The note that the demo is being written goes to `say` (stderr where stdout is JSON).
    std::string inputPath(const std::string& file, const std::string& demo,
                          std::FILE* say = stdout) const;
    /// What a cache::Workspace on `file` needs from these flags (backend, cache folder), and
    /// the bound of each step's bake (--memory; 0: none).
    cache::WorkspaceOptions workspace(const std::string& file, const ingest::OpenOptions& open,
                                      double bakeMemory = 0) const {
        return {file, open, cacheRoot(), backendChoice(), bakeMemory, "--memory"};
    }
    std::filesystem::path cacheRoot() const {
        return cache.empty() ? cache::DiskCache::defaultRoot() : std::filesystem::path(cache);
    }
};

}  // namespace plume::cli
