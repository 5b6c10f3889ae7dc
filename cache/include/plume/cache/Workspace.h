// SPDX-License-Identifier: MIT
// What every command and the viewer set up before their first step, in one place: the dataset
// (opened once, shared by every thread: Dataset.h), the bake plan, the disk cache, the bakers
// and streaming sources for a product request, the normalisation reference and the header
// lines that say all of it. Two stages, because commands check their outputs against the
// dataset's files before anything is planned or baked:
//
//   Workspace ws({file, open, cacheRoot, backend});   // opens the dataset
//   ...check outputs against ws.dataset().files()...
//   ws.plan(planOptions);                            // readable step, radius rule, grid limit
//   StepBaker b = ws.baker(products);                // or ws.source(products) for streaming
#pragma once
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plume/cache/DiskCache.h"
#include "plume/cache/ProductRequest.h"
#include "plume/cache/StepBaker.h"
#include "plume/ingest/BakePlan.h"
#include "plume/ingest/Dataset.h"
#include "plume/kernels/Bake.h"

namespace plume::cache {

class StepBakerSource;

struct WorkspaceOptions {
    std::filesystem::path file;
    ingest::OpenOptions open;
    std::filesystem::path cacheRoot;  ///< DiskCache::defaultRoot() when empty
    kernels::Backend backend = kernels::Backend::Auto;
    /// Bounds each step's bake (StepBakerOptions::memoryBytes; 0: none), named by `memoryFlag`.
    double bakeMemory = 0;
    std::string memoryFlag = "--memory";
};

class Workspace {
  public:
    /// Opens the dataset read-only. Throws IngestError naming the file.
    explicit Workspace(WorkspaceOptions options);
    ~Workspace();
    Workspace(const Workspace&) = delete;
    Workspace& operator=(const Workspace&) = delete;

    const std::filesystem::path& file() const noexcept { return mOptions.file; }
    const ingest::Dataset& dataset() const noexcept { return mDataset; }
    DiskCache& disk() noexcept { return mDisk; }
    const DiskCache& disk() const noexcept { return mDisk; }

    /// Plans the bake: refuses a dataset without a readable step (saying why), then the radius
    /// rule (ingest::planBake). A grid beyond the limit is refused by the first bake, not here
    /// (a sequence in the disk cache needs none). Throws IngestError / plume::Error. Once.
    const ingest::BakePlan& plan(const ingest::BakePlanOptions& options);
    /// The plan made by plan(options); throws plume::Error before it.
    const ingest::BakePlan& plan() const;
    DensityParams params() const;

    /// The backend asked for, and the one it resolves to here with why ("" when as asked).
    kernels::Backend backendChoice() const noexcept { return mOptions.backend; }
    kernels::Backend backend() const noexcept { return mResolved; }
    const std::string& backendNote() const noexcept { return mResolvedWhy; }

    /// A baker of `products` on this workspace's dataset, plan and disk cache.
    StepBaker baker(ProductRequest products, bool force = false, bool deferStore = false);
    /// The streaming cache's source of `products` (StepBakerSource).
    std::unique_ptr<StepBakerSource> source(ProductRequest products);

    /// The per-step maxima the disk cache holds for this plan.
    BakeIndex index() const;
    /// The density maximum over every step, once every step is in the cache: the
    /// normalisation reference that keeps colours steady across a sequence.
    std::optional<double> allStepsMax() const;

    /// The lines every command prints under its title, each starting with two spaces:
    /// kernel, voxel, backend, cache folder and products.
    std::vector<std::string> header(const ProductRequest& products) const;
    /// The plan's warnings (radius rule, seeding region, grid size), for one warning style.
    const std::vector<std::string>& warnings() const;

  private:
    StepBakerOptions bakerOptions(ProductRequest products, bool force, bool deferStore) const;
    WorkspaceOptions mOptions;
    ingest::Dataset mDataset;
    DiskCache mDisk;
    std::optional<ingest::BakePlan> mPlan;
    std::string mResolvedWhy;  // before mResolved: its initialiser writes it
    kernels::Backend mResolved;
};

}  // namespace plume::cache
