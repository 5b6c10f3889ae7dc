// SPDX-License-Identifier: MIT
// The steps of a cluster bake too large for one rank's --memory at once (docs/CLUSTER.md): the
// rank that is handed such a step only cuts it (the counting pass of TiledBake.h); every rank then
// bakes whichever of all the cut steps' tiles is next and writes it into the cache's tiles/ folder
// (an entry with the envelope, atomically), and one rank per step merges its tiles into the
// step's entries, as the single-process bake would have written them. Three rounds of
// MpiJob::distribute: the steps, the tiles, the merges.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "BakeRun.h"
#include "MpiJob.h"

namespace plume::cli {

/// Round 1's work on step `i`: what bakeStep does (a StepReport as JSON), except that a step
/// baked within --memory in two or more slabs is only cut: the text is then its cut (isCut).
std::string bakeOrCut(cache::Workspace& ws, cache::StepBaker& baker, std::size_t i);
bool isCut(const std::string& text);

/// Rounds 2 and 3, on every rank, over the cuts rank 0 collected in round 1 (`cuts`: empty on
/// the other ranks). Every step's report goes to `tally` on rank 0 (a tile that failed fails its
/// step, naming the rank and the tile). Returns, on rank 0, each rank's busy seconds in both.
std::vector<double> spreadTiles(MpiJob& job, cache::Workspace& ws, cache::StepBaker& baker,
                                const std::vector<std::string>& cuts, BakeTally& tally);

}  // namespace plume::cli
