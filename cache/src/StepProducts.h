// SPDX-License-Identifier: MIT
// The products of a step behind one interface, which StepBaker iterates in its three phases:
// load (from the disk cache, any thread), read (the step's rows from the file, one thread at a
// time) and compute + store (the bake thread). Each product loads, computes and stores only
// itself; what one needs of another (the AO of the step's density) goes through the step being
// assembled. Private to the cache module.
#pragma once
#include <atomic>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "plume/cache/StepBaker.h"

namespace plume::cache {

/// Work done so far, for the tests that check that only what a scene asks for is computed.
struct BakerCounters {
    std::atomic<std::size_t> densityBakes{0}, gradientBakes{0}, particleProducts{0};
    std::atomic<std::size_t> occlusionBakes{0}, occlusionDensityBakes{0}, arrowComputations{0};
};

/// What every product of one baker shares (held on the heap: a moved baker keeps it).
struct StepContext {
    const ingest::Dataset& dataset;
    ingest::BakePlan plan;
    DensityParams params;
    DiskCache* disk;
    kernels::Backend backend;
    ProductRequest request;
    BakerCounters counters;
    double memoryBytes = 0;  ///< StepBakerOptions::memoryBytes
    std::string memoryFlag;
};

/// What a product that was not loaded needs from the read of the step's rows.
struct ReadNeeds {
    bool rows = false;       ///< the step must be read at all
    bool positions = false;  ///< its positions in the plan's frame (StepInput::xyz), for a bake
    std::vector<std::string> attributes;
};

/// What every product a step lacks needs from the read, together.
struct ReadNeedsSummary {
    ReadNeeds needs;
    bool onlyDensity = true;  ///< no product but the density needs the rows
};

class StepProduct {
  public:
    virtual ~StepProduct() = default;
    virtual ProductKind kind() const noexcept = 0;
    /// What its cache entry is keyed by besides the source, the density parameters and the
    /// step; "" for a product that is not kept on disk.
    virtual std::string key() const = 0;
    /// Phase 1: from the disk cache into `in.assembled`; false when absent (a damaged or stale
    /// entry adds a warning to `in`). Thread-safe.
    virtual bool load(const StepContext& c, StepInput& in) const = 0;
    /// What it needs from the read when it was not loaded.
    virtual void needs(const StepContext& c, const StepInput& in, ReadNeeds& needs) const = 0;
    /// Phase 2, on the reading thread: takes what it needs from the rows (null when no product
    /// needed them read) into `in.assembled`. Returns true when it is done (nothing left for
    /// compute()).
    virtual bool read(StepContext& c, const ingest::ParticleStep* rows, StepInput& in) = 0;
    /// Phase 3: computes into `out.step` (what load() and read() assembled), with its times.
    /// Thread-safe.
    virtual void compute(StepContext& c, StepInput& in, StepOutcome& out) const = 0;
    /// Writes what compute() made of `step` to the disk cache; returns the bytes written.
    /// Throws CacheWriteError / plume::Error naming the file (callers guard it).
    virtual std::size_t store(const StepContext& c, const StepStore& what,
                              const BakedStep& step) const = 0;
    /// Bytes it holds in `step` (beyond sizeof(BakedStep)).
    virtual std::size_t bytes(const BakedStep& step) const = 0;
};

/// The products of `c.request`, in the order they are computed (density before what uses it).
/// Throws plume::Error for bad arrow parameters.
std::vector<std::unique_ptr<StepProduct>> makeProducts(const StepContext& c);

}  // namespace plume::cache
