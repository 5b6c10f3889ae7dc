// SPDX-License-Identifier: MIT
// A baked step on demand: the products a ProductRequest names, each from the disk cache when it
// holds a valid entry, else computed and stored. Only what was asked for is computed: no
// gradient unless asked, and a gradient asked for later is added without rewriting the density.
// get() runs three phases that a streaming source runs on different threads: load (disk), read
// (HDF5) and bake (+ store). The products behind it: StepProducts.h (private).
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plume/cache/BakedStep.h"
#include "plume/cache/DiskCache.h"
#include "plume/cache/OcclusionProduct.h"
#include "plume/cache/ProductRequest.h"
#include "plume/cache/TiledBake.h"
#include "plume/ingest/BakePlan.h"
#include "plume/ingest/Dataset.h"
#include "plume/kernels/Bake.h"

namespace plume::cache {

struct StepBakerOptions {
    ProductRequest products;  ///< what each step is made of; nothing else is computed
    kernels::Backend backend = kernels::Backend::Auto;
    bool force = false;  ///< recompute even when the disk cache holds the products
    /// Computed products are not written by bake(): the outcome's `pendingStore` says what
    /// store() writes later (a picture shown first, its cache entries written after it).
    bool deferStore = false;
    /// The bound of one step's bake (bytes; 0: none): a step whose rows, bake copies and grid
    /// would not fit is streamed from its file instead of read whole, and baked in slabs
    /// (TiledBake.h) when even its particles and grid do not fit at once. Only a density (and
    /// the AO from it) is baked so: particles and an AO of its own need the rows held.
    double memoryBytes = 0;
    std::string memoryFlag = "--memory";  ///< the flag that raises it, for messages
};

/// What a bake computed and has not written yet (StepBakerOptions::deferStore).
struct StepStore {
    ingest::SourceIdentity source;
    std::size_t step = 0;
    std::uint32_t products = 0;  ///< bit i: the baker's product i (in kinds() order)
    bool writeDensity = true;    ///< false: only the gradient was missing on disk
};

struct StepOutcome {
    BakedStep step;
    bool fromDisk =
        false;  ///< the density (or, without one, every product) came from the disk cache
    kernels::Backend backend = kernels::Backend::Tbb;  ///< when baked
    std::string device;
    double readSeconds = 0, bakeSeconds = 0, writeSeconds = 0, loadSeconds = 0;
    std::size_t bytesWritten = 0;
    double occlusionSeconds = 0;  ///< AO computed (with its own density bake when it needed one)
    double bricksSeconds = 0;     ///< the compact form built from the baked blocks (in bakeSeconds)
    std::size_t particles = 0;    ///< baked (after NaN/Inf and unplaceable drops)
    std::size_t dropped = 0;      ///< NaN/Inf rows and unplaceable particles
    std::vector<std::string> warnings;
    std::optional<StepStore> pendingStore;  ///< with deferStore: what StepBaker::store writes
    std::optional<TiledBakeStats> bounded;  ///< a bake within StepBakerOptions::memoryBytes
};

/// One step on its way through the phases: what load() found and read() added, for bake().
/// Its buffers are reused from step to step.
struct StepInput {
    std::size_t step = 0;
    ingest::SourceIdentity source;
    BakedStep assembled;       ///< the products loaded or made so far
    std::uint32_t loaded = 0;  ///< bit i: the baker's product i came from the disk cache
    std::uint32_t made = 0;    ///< bit i: product i was computed (by read() or bake())
    std::vector<float> xyz;    ///< positions relative to the plan's frame origin, for a bake
    double time = 0;           ///< set by read() when it read the rows
    std::size_t count = 0;     ///< particles read
    std::size_t droppedNonFinite = 0;  ///< NaN/Inf rows the read dropped
    bool densityOnDisk = false;        ///< only the gradient is missing: the density file is kept
    bool densityLoaded = false;        ///< the density (and its metadata) came from the disk cache
    bool streamed = false;  ///< not read: the bake streams the step within the memory bound
    std::optional<TiledBake> prebaked;  ///< a streamed density baked elsewhere (StepBaker::finish)
    double readSeconds = 0, loadSeconds = 0;
    std::vector<std::string> warnings;
};

class StepProduct;
struct StepContext;
struct ReadNeedsSummary;

class StepBaker {
  public:
    /// `disk` may be null (bake only, nothing stored). The dataset must outlive the baker.
    /// Throws plume::Error for a request that cannot be served (ProductRequest::problem) or
    /// bad arrow parameters.
    StepBaker(const ingest::Dataset& dataset, ingest::BakePlan plan, StepBakerOptions options,
              DiskCache* disk);
    ~StepBaker();
    StepBaker(StepBaker&&) noexcept;

    /// Step `i` (throws plume::Error / IngestError naming the step when it cannot be read).
    StepOutcome get(std::size_t i);

    /// Phase 1: step `i` from the disk cache when it holds every product; otherwise nothing,
    /// with `input` holding what was found (a damaged entry's warning). Thread-safe.
    std::optional<StepOutcome> load(std::size_t i, StepInput& input) const;
    /// Phase 2: reads what the missing products need into `input` (the step's rows only when
    /// one needs them; arrows read their window). Not thread-safe: one reading thread at a time
    /// (it recycles one ParticleStep buffer). Throws IngestError naming the step.
    void read(std::size_t i, StepInput& input);
    /// Phase 3: computes the missing products of `input` and stores them in the disk cache.
    /// Thread-safe (the disk cache publishes atomically); throws plume::Error on a bake failure.
    /// A failed cache write is one warning in the outcome, and the step goes on from memory.
    StepOutcome bake(StepInput& input) const;
    /// Writes what a deferred bake left (`pending`, of `step`) into the disk cache; returns the
    /// bytes written (0 when the cache cannot be written: said once in `warnings`). Nothing
    /// without a disk cache. Thread-safe like bake().
    std::size_t store(const BakedStep& step, const StepStore& pending,
                      std::vector<std::string>* warnings = nullptr) const;

    /// The slabs of a bounded bake spread over processes (the cluster bake): whether read()
    /// would stream step `i` after `input`'s load (its held bake above the bound and only the
    /// density to make), its cut, one tile's owned blocks (TiledBake.h's bakeTile with this
    /// baker's plan, backend and bound), and the step finished from the union of its tiles, each
    /// from `tiles` (the products after the density and the store: what get() does).
    bool streams(std::size_t i, const StepInput& input) const;
    TileCut cut(std::size_t i) const;
    kernels::BakeOutcome bakeTile(std::size_t i, const TileCut& cut, std::size_t k,
                                  TiledBakeStats& stats) const;
    StepOutcome finish(std::size_t i, StepInput& input, const TileCut& cut, const TileFn& tiles);

    /// Work done so far, for tests that check that only what a scene asks for is computed.
    std::size_t densityBakes() const noexcept;
    /// Of those, the bakes that also computed the gradient (eq. 2).
    std::size_t gradientBakes() const noexcept;
    std::size_t particleProducts() const noexcept;
    std::size_t occlusionBakes() const noexcept;
    /// Densities baked for the AO alone (the scene asked for no density, or its bricks were
    /// loaded: no blocks to compute it from).
    std::size_t occlusionDensityBakes() const noexcept;
    /// Arrow windows read and clustered (not disk loads).
    std::size_t arrowComputations() const noexcept;

    const ingest::BakePlan& plan() const noexcept;
    const ProductRequest& products() const noexcept { return mOptions.products; }
    /// Each product's cache key (ProductRequest::kinds() order; "" for one not kept on disk).
    std::vector<std::string> productKeys() const;
    DensityParams params() const noexcept;
    /// Bytes each product holds in `step`, in products().kinds() order.
    std::vector<std::pair<ProductKind, std::size_t>> productBytes(const BakedStep& step) const;

  private:
    const ingest::Dataset& mDataset;
    StepBakerOptions mOptions;
    DiskCache* mDisk;
    std::unique_ptr<StepContext> mContext;  // the plan, the request and the counters
    std::vector<std::unique_ptr<StepProduct>> mProducts;
    std::uint32_t mStorable = 0;  // products kept on disk
    ingest::ParticleStep mRows;   // recycled between steps: no fresh pages per step
    StepInput mInput;             // get()'s, recycled too
    void start(std::size_t i, StepInput& in) const;
    /// What the products `in` lacks need from the read; `onlyDensity`: no other needs the rows.
    ReadNeedsSummary pending(const StepInput& in) const;
    bool streams(std::size_t i, const ReadNeedsSummary& pending) const;
    std::uint32_t all() const noexcept { return (std::uint32_t(1) << mProducts.size()) - 1; }
    void finishMeta(StepInput& in, StepOutcome& out) const;
};

}  // namespace plume::cache
