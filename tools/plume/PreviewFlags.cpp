// SPDX-License-Identifier: MIT
#include "PreviewFlags.h"

#include <cstdio>
#include <string>

#include "plume/Error.h"

namespace plume::cli {

void PreviewFlags::add(CLI::App& command) {
    command
        .add_option("--preview-stride", stride,
                    "The preview's sample: every N-th row of the step; 0: automatic "
                    "(docs/ACCURACY.md)")
        ->capture_default_str();
    command
        .add_option("--preview-voxel", voxel,
                    "The preview's voxel: this many times the bake's (same radius)")
        ->capture_default_str();
}

cache::PreviewParams PreviewFlags::params() const {
    const cache::PreviewParams p{stride, voxel};
    if (const auto why = p.problem())
        throw plume::UsageError(*why + " (--preview-stride, --preview-voxel)");
    return p;
}

std::string previewNote(std::size_t step, const cache::PreviewParams& params,
                        const cache::PreviewOutcome& preview) {
    char b[320];
    std::snprintf(b, sizeof b,
                  "step %zu: a preview, not the exact bake: %s, voxel %dh (%zu of %zu rows, "
                  "density x%.4g), voxel %.4g; %s",
                  step, cache::everyNthRow(preview.stride).c_str(), params.voxelFactor,
                  preview.sampled, preview.declared, preview.scale, preview.step.meta.voxelSize,
                  preview.fromDisk ? "from the disk cache" : "baked now");
    return b;
}

}  // namespace plume::cli
