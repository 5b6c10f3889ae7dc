// SPDX-License-Identifier: MIT
// One step's density baked within a memory bound: the step is streamed from its file (never
// held), and when its particles and grid would not fit the bound at once it is baked in slabs
// of 8-voxel blocks along one axis, each from the particles within the kernel's reach of it
// (a halo of r), read by one more streamed pass over the step. Each slab keeps the blocks it
// owns, so the union is the untiled grid (the same particles reach each voxel; sums taken in
// another grouping differ in the last bits: within the backends' tolerance).
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "plume/ingest/BakePlan.h"
#include "plume/ingest/Dataset.h"
#include "plume/kernels/Bake.h"

namespace plume::cache {

/// What bakeBounded did, for --stats, the bench and the tests.
struct TiledBakeStats {
    std::size_t tiles = 0;   ///< slabs baked (1: the whole step at once)
    std::size_t passes = 0;  ///< streamed reads of the step (a counting pass, then one per tile)
    int axis = 0;            ///< the slabs' axis (0 x, 1 y, 2 z)
    std::size_t largestTile = 0;  ///< particles of the largest slab with its halo
    double tileBytes = 0;         ///< the working set allowed to one slab (its particles and grid)
    double estimatedPeakBytes = 0;  ///< the largest slab's estimated working set
    double readSeconds = 0, bakeSeconds = 0;
    int ranks = 0;  ///< the ranks of a cluster bake its slabs were baked on; 0: this process
};

struct TiledBake {
    kernels::BakeOutcome baked;  ///< the whole step's blocks, sorted by origin
    ingest::StreamedStep step;   ///< time, kept count, drops, warnings
    TiledBakeStats stats;
};

/// A bounded bake's cut of one step, from its counting pass: which 8-voxel slabs along `axis`
/// each tile owns. Small: it travels between the ranks of a cluster bake, which bake the tiles
/// of one step on several ranks (tools/plume/ClusterBake.cpp).
struct TileCut {
    struct Tile {
        std::size_t first = 0, last = 0;  ///< slabs [first, last], counted from `base`
        std::size_t particles = 0;        ///< with the halo
        double bytes = 0;                 ///< estimated working set
    };
    int axis = 0;
    std::int64_t base = 0;        ///< the first slab, in 8-voxel units along `axis`
    std::vector<Tile> tiles;      ///< one: the whole step at once
    std::size_t unplaceable = 0;  ///< particles no backend can place (beyond 2^23 voxels)
    ingest::StreamedStep step;    ///< time, kept count, drops, warnings
    TiledBakeStats stats;         ///< the counting pass's: axis, tileBytes, readSeconds, passes 1
};

/// Bytes the binned bake holds per particle besides its grid (the particle's float xyz and its
/// binned copy, with the binning's slack): the model the slabs are cut by.
inline constexpr double kBakeBytesPerParticle = 32.0;

/// Bakes step `step` of `dataset` in the plan's frame with `settings` on `backend`, holding at
/// most about `memoryBytes` (0: no bound): half for one slab's particles and grid, half for the
/// blocks kept so far. Throws plume::Error naming `limitFlag` when one 8-voxel slab alone does
/// not fit, or the kept blocks outgrow the bound; IngestError when the step cannot be read.
/// `maxTileBytes` (> 0) caps the slab's share below the bound's half: tests cut tiny slabs.
TiledBake bakeBounded(const ingest::Dataset& dataset, std::size_t step,
                      const ingest::BakePlan& plan, const kernels::KdeSettings& settings,
                      kernels::Backend backend, double memoryBytes,
                      const std::string& limitFlag = "--memory", double maxTileBytes = 0);

/// bakeBounded in its three parts, for a caller that spreads the tiles (the cluster bake):
/// the counting pass and the cut (throws like bakeBounded for a slab that cannot fit alone);
TileCut cutStep(const ingest::Dataset& dataset, std::size_t step, const ingest::BakePlan& plan,
                const kernels::KdeSettings& settings, double memoryBytes,
                const std::string& limitFlag = "--memory", double maxTileBytes = 0);
/// tile `k` of `cut` from one more streamed pass: the blocks it owns alone (all of them for a
/// cut of one tile), unsorted; `keptBytes` is what the caller holds of the step already (its
/// bake may take what is left of `memoryBytes`); adds its pass and times to `stats`;
kernels::BakeOutcome bakeTile(const ingest::Dataset& dataset, std::size_t step,
                              const ingest::BakePlan& plan, const kernels::KdeSettings& settings,
                              kernels::Backend backend, const TileCut& cut, std::size_t k,
                              double memoryBytes, double keptBytes, TiledBakeStats& stats);
/// and the union of the cut's tiles, each from `tile(k, keptBytes, stats)` in turn (its owned
/// blocks; `keptBytes`: what the union holds so far), checked against the bound as it grows
/// (throws plume::Error naming `limitFlag`), sorted: what bakeBounded returns.
using TileFn =
    std::function<kernels::BakeOutcome(std::size_t k, double keptBytes, TiledBakeStats& stats)>;
TiledBake mergeTiles(const TileCut& cut, const TileFn& tile, bool gradient, double memoryBytes,
                     const std::string& limitFlag = "--memory");

/// What the ordinary path (the whole step read, then baked) holds for `particles` with the
/// plan's grid: the rows (offsets and ids), the bake's xyz and its binned copy, and the grid.
double heldBakeBytes(double particles, const ingest::BakePlan& plan, bool gradient) noexcept;

}  // namespace plume::cache
