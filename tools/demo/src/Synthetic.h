// SPDX-License-Identifier: MIT
// Private: the synthetic benchmark flow (Synthetic.cpp), shared by generate() and writeDemo().
#pragma once
#include <cstddef>
#include <cstdint>

#include "plume/demo/Demo.h"

namespace plume::ingest {
class H5PartWriter;
}

namespace plume::demo {

/// Rows [first, first + n) of step `step`: positions, and velocities when vx is not null
/// (then vy and vz are too). Parallel (TBB); the same arguments give the same values.
void syntheticRows(std::uint64_t seed, std::size_t step, std::size_t first, std::size_t n, float* x,
                   float* y, float* z, float* vx, float* vy, float* vz);

/// The torus the particles fill (its volume sets the KDE radius).
SeedRegion syntheticSeedRegion();

struct SyntheticStats {
    double bytes = 0;  ///< of particle data handed to HDF5
};

/// Writes options.steps steps of options.particles rows (x, y, z, id; velocity_0..2 when
/// options.velocity) to `writer`, slab by slab: memory stays bounded by two 4 Mi-row slabs
/// whatever the particle count, and the next slab is computed while this one is written.
SyntheticStats writeSynthetic(const DemoOptions& options, ingest::H5PartWriter& writer);

}  // namespace plume::demo
