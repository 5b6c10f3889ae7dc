// SPDX-License-Identifier: MIT
// A baked step on demand: from the disk cache when it holds a valid entry, else read, baked and
// stored. Only what was asked for is computed: no gradient unless asked, and a gradient asked
// for later is added without rewriting the density. get() runs three phases that a streaming
// source runs on different threads: load (disk), read (HDF5) and bake (+ store).
#pragma once
#include <atomic>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "plume/cache/BakedStep.h"
#include "plume/cache/DiskCache.h"
#include "plume/cache/OcclusionProduct.h"
#include "plume/ingest/BakePlan.h"
#include "plume/ingest/Dataset.h"
#include "plume/kernels/Bake.h"

namespace plume::cache {

struct StepBakerOptions {
    bool gradient = false;
    kernels::Backend backend = kernels::Backend::Auto;
    bool force = false;  ///< rebake even when the disk cache holds the step
    /// Baked grids are not written by bake(): the outcome's `pendingStore` says what store()
    /// writes later (a picture shown first, its cache entry written after it).
    bool deferStore = false;
    /// Trajectory arrows with these parameters as a product of each step (StepBakerSource).
    std::optional<ArrowParams> arrows;
    bool density = true;  ///< false: no density at all (sphere/points modes without AO)
    /// The particles themselves (positions, ids, these attributes) as a product of each step.
    std::optional<ParticleRequest> particles;
    /// Ambient occlusion (OcclusionProduct.h) as a product of each step; nullopt: none at all.
    std::optional<OcclusionParams> occlusion;
};

struct StepOutcome {
    BakedStep step;
    bool fromDisk = false;
    kernels::Backend backend = kernels::Backend::Tbb;  ///< when baked
    std::string device;
    double readSeconds = 0, bakeSeconds = 0, writeSeconds = 0, loadSeconds = 0;
    std::size_t bytesWritten = 0;
    double occlusionSeconds = 0;  ///< AO computed (with its own density bake when it needed one)
    std::size_t particles = 0;    ///< baked (after NaN/Inf and unplaceable drops)
    std::size_t dropped = 0;      ///< NaN/Inf rows and unplaceable particles
    std::vector<std::string> warnings;
    /// With StepBakerOptions::deferStore: the grids still to be written by StepBaker::store.
    struct PendingStore {
        ingest::SourceIdentity source;
        bool writeDensity = true;  ///< false: only the gradient was missing on disk
    };
    std::optional<PendingStore> pendingStore;
};

/// A step read and put in the plan's frame, waiting for its bake: what read() hands to bake().
struct StepInput {
    std::size_t step = 0;
    ingest::SourceIdentity source;
    std::vector<float> xyz;  ///< positions relative to the plan's frame origin (buffer reused)
    double time = 0;
    std::size_t count = 0;             ///< particles read
    std::size_t droppedNonFinite = 0;  ///< NaN/Inf rows the read dropped
    bool densityOnDisk = false;  ///< only the gradient is missing: the density file is kept
    std::optional<BakedStep> fromDisk;     ///< the density came from disk; only particles were read
    std::optional<ParticleSet> particles;  ///< when asked for (moved into the step by bake())
    std::optional<kernels::OcclusionGrid> occlusion;  ///< AO loaded from disk (moved into the step)
    double readSeconds = 0;
    std::vector<std::string> warnings;
};

class StepBaker {
public:
    /// `disk` may be null (bake only, nothing stored). The dataset must outlive the baker.
    StepBaker(const ingest::Dataset& dataset, ingest::BakePlan plan, StepBakerOptions options,
              DiskCache* disk);

    /// Step `i` (throws plume::Error / IngestError naming the step when it cannot be read).
    StepOutcome get(std::size_t i);

    /// Phase 1: step `i` from the disk cache when it holds a valid entry; otherwise nothing, with
    /// `input` started for step `i` (a damaged entry's warning, whether the density is there).
    /// Thread-safe.
    std::optional<StepOutcome> load(std::size_t i, StepInput& input) const;
    /// Phase 2: reads step `i` into `input` (its buffers reused). Not thread-safe: it recycles
    /// one ParticleStep buffer. Throws IngestError naming the step.
    void read(std::size_t i, StepInput& input);
    /// Phase 3: bakes `input` and stores it in the disk cache (the density only when asked
    /// for; the particle product is moved from `input` into the step). Thread-safe (the disk
    /// cache publishes atomically); throws plume::Error on a bake failure. A failed cache write
    /// is one warning in the outcome, and the step goes on from memory.
    StepOutcome bake(StepInput& input) const;
    /// Writes what a deferred bake left (`pending`, of `step`) into the disk cache; returns the
    /// bytes written (0 when the cache cannot be written: said once in `warnings`). Nothing
    /// without a disk cache. Thread-safe like bake().
    std::size_t store(const BakedStep& step, const StepOutcome::PendingStore& pending,
                      std::vector<std::string>* warnings = nullptr) const;

    /// Work done so far, for tests that check that only what a scene asks for is computed.
    std::size_t densityBakes() const noexcept { return mDensityBakes.load(); }
    /// Of those, the bakes that also computed the gradient (eq. 2).
    std::size_t gradientBakes() const noexcept { return mGradientBakes.load(); }
    std::size_t particleProducts() const noexcept { return mParticleProducts.load(); }
    std::size_t occlusionBakes() const noexcept { return mOcclusionBakes.load(); }
    /// Densities baked for the AO alone (the scene asked for no density).
    std::size_t occlusionDensityBakes() const noexcept { return mOcclusionDensityBakes.load(); }

    const ingest::BakePlan& plan() const noexcept { return mPlan; }
    DensityParams params() const noexcept;

private:
    const ingest::Dataset& mDataset;
    ingest::BakePlan mPlan;
    StepBakerOptions mOptions;
    DiskCache* mDisk;
    ingest::ParticleStep mStep;  // recycled between steps: no fresh pages per step
    StepInput mInput;            // get()'s, recycled too
    mutable std::atomic<std::size_t> mDensityBakes{0}, mGradientBakes{0}, mParticleProducts{0};
    mutable std::atomic<std::size_t> mOcclusionBakes{0}, mOcclusionDensityBakes{0};
    void attachOcclusion(StepOutcome& out, StepInput& in) const;
};

}  // namespace plume::cache
