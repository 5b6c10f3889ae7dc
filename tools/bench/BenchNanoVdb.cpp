// SPDX-License-Identifier: MIT
#include "BenchNanoVdb.h"

#include <cstring>

#include <nanovdb/util/OpenToNanoVDB.h>

#include "plume/cache/VdbGrids.h"

namespace plume::bench {

std::vector<std::uint32_t> nanoVdbWords(const cache::BakedStep& step) {
    // Index space only matters here: the sampler works in voxel coordinates, like the atlas.
    const auto grid =
        cache::toDensityGrid(step.blocks, {{0, 0, 0}, step.frame.voxelSize}, step.meta);
    auto handle = nanovdb::openToNanoVDB(*grid);
    std::vector<std::uint32_t> words((handle.size() + 3) / 4, 0u);
    std::memcpy(words.data(), handle.data(), handle.size());
    return words;
}

}  // namespace plume::bench
