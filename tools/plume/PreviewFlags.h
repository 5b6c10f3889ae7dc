// SPDX-License-Identifier: MIT
// The preview's knobs (issue 16), shared by plume render (--preview) and plume view (a preview
// first for an unbaked step, unless --no-preview): how sparse its sample and how coarse its
// voxel. The defaults are chosen from the quality table in docs/ACCURACY.md.
#pragma once
#include <CLI/CLI.hpp>

#include <cstddef>

#include "plume/cache/Preview.h"

namespace plume::cli {

struct PreviewFlags {
    std::size_t stride = cache::PreviewParams{}.stride;
    int voxel = cache::PreviewParams{}.voxelFactor;

    void add(CLI::App& command);
    /// Throws plume::UsageError for a stride or factor out of range, naming the flag.
    cache::PreviewParams params() const;
};

/// "step 3: a preview, not the exact bake: every 16th row (62,500 of 1,000,000 particles,
/// density x16), voxel 2h (0.031)": what the commands say of a preview they show.
std::string previewNote(std::size_t step, const cache::PreviewParams& params,
                        const cache::PreviewOutcome& preview);

}  // namespace plume::cli
