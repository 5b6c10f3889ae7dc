// SPDX-License-Identifier: MIT
// The preview of a step (issue 16): what an unbaked step shows first, until its exact bake
// replaces it. Every stride-th row of the step (a subsample spread over the whole step: files
// sorted in space are not cut to a corner; H5Part reads it with a strided selection, so only
// those rows are converted), baked with the plan's radius on a voxel voxelFactor times the
// plan's, its density scaled by N / n (rows declared / rows sampled) so that it estimates the
// same density and the normalisation matches, in the compact form (u16 bricks: it uploads as
// the exact step does). A product of its own on disk: stepNNNNNN.preview-KEY.bin beside the
// step's exact entries (the plan's folder), in the entry envelope with its own kind, so the
// exact bake's plan, keys and index never see it. docs/ACCURACY.md measures it.
#pragma once
#include <atomic>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "plume/cache/BakedStep.h"
#include "plume/ingest/BakePlan.h"
#include "plume/ingest/Dataset.h"
#include "plume/kernels/Bake.h"

namespace plume::cache {

class DiskCache;

struct PreviewParams {
    /// The automatic stride's sample (rows) and its sparsest stride: from the quality table in
    /// docs/ACCURACY.md (>= 30 dB in every case measured, 0.17 s for a 1e7 step).
    static constexpr std::size_t kAutoRows = 250000, kAutoMaxStride = 16;
    /// Every stride-th row of the step; 0: automatic, rows / kAutoRows within 1..kAutoMaxStride
    /// (a small step is sampled whole: its preview only saves the finer voxel).
    std::size_t stride = 0;
    int voxelFactor = 2;  ///< its voxel: this many times the plan's (same radius)
    bool operator==(const PreviewParams&) const = default;
    /// The stride for a step of `rows` rows.
    std::size_t strideFor(std::size_t rows) const noexcept;
    /// What names a step's entry besides the source, the plan and the step: "s16-v2" (the
    /// stride used).
    std::string key(std::size_t stride) const;
    /// "every 16th row, voxel 2h", or "automatic stride (...), voxel 2h".
    std::string describe() const;
    /// Why these cannot be used (a stride or factor out of range), or nothing.
    std::optional<std::string> problem() const;
};

/// "every row", "every 2nd row", "every 16th row".
std::string everyNthRow(std::size_t stride);

struct PreviewOutcome {
    BakedStep step;  ///< bricks (u16) at the preview's voxel; meta.maxDensity scaled by N / n
    bool fromDisk = false;
    std::size_t declared = 0;  ///< N: rows the step declares
    std::size_t stride = 1;    ///< the stride used
    std::size_t sampled = 0;   ///< n: rows read (every stride-th)
    double scale = 1;          ///< N / n, applied to the density
    double readSeconds = 0, bakeSeconds = 0, loadSeconds = 0, writeSeconds = 0;
    std::size_t bytesWritten = 0;
    std::vector<std::string> warnings;
};

class PreviewBaker {
  public:
    /// `plan` is the exact bake's (its radius, frame and folder); `disk` may be null. The
    /// dataset must outlive the baker. Throws plume::Error for bad parameters.
    PreviewBaker(const ingest::Dataset& dataset, ingest::BakePlan plan, PreviewParams params,
                 DiskCache* disk, kernels::Backend backend = kernels::Backend::Tbb);

    /// Step `i`'s preview: from the disk cache when it holds a valid one, else read, baked and
    /// stored (a failed write is one warning; the preview goes on from memory). Throws
    /// IngestError / plume::Error naming the step when it cannot be read or baked. Thread-safe.
    PreviewOutcome get(std::size_t i) const;
    /// Where step `i`'s preview lives in the disk cache (empty without one).
    std::filesystem::path path(std::size_t i) const;

    const PreviewParams& params() const noexcept { return mParams; }
    /// The preview's voxel (voxelFactor times the plan's).
    double voxelSize() const noexcept;
    /// Previews baked so far (not disk loads), for tests.
    std::size_t bakes() const noexcept { return mBakes; }

  private:
    const ingest::Dataset& mDataset;
    ingest::BakePlan mPlan;
    PreviewParams mParams;
    DiskCache* mDisk;
    kernels::Backend mBackend;
    mutable std::atomic<std::size_t> mBakes{0};
    std::optional<BakedStep> load(std::size_t i, PreviewOutcome& out) const;
    void bake(std::size_t i, PreviewOutcome& out) const;
};

}  // namespace plume::cache
