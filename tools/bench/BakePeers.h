// SPDX-License-Identifier: MIT
// The peers of the bake benchmark (issue 4), behind plain types: the paper's k-d tree gather
// (nanoflann) and the machine's fp32 peak. OpenVDB's rasterizers are in BakePeersVdb.h (C++17).
// No nanoflann type crosses this header.
#pragma once
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "BakePeersVdb.h"
#include "plume/kernels/Kde.h"

namespace plume::bench {

/// The first paper's gather (sec. 4.1): a k-d tree over the particles, then for every voxel
/// a radius search of r and the sum of eq. 1 (and eq. 2) over the particles found. The
/// search hands each neighbour straight to the sum (nanoflann's custom result set) instead of
/// collecting a list first: the same tree walk, strictly less work than radiusSearch + sum.
class KdTreeGather {
  public:
    /// Builds the tree over `xyz` (float triples, the grid's frame), timed in buildSeconds().
    /// `leafSize` is nanoflann's maximum leaf size.
    explicit KdTreeGather(std::span<const float> xyz, std::size_t leafSize = 10);
    ~KdTreeGather();
    KdTreeGather(const KdTreeGather&) = delete;
    KdTreeGather& operator=(const KdTreeGather&) = delete;

    double buildSeconds() const noexcept;
    /// Evaluates eq. 1 (and eq. 2 when s.gradient) at every voxel with density > 0 in
    /// `activeSet`, TBB-parallel over voxels; `out` gets activeSet's blocks and layout (voxels
    /// outside the active set stay 0). Returns the gather's time.
    double gather(const plume::kernels::KdeBlocks& activeSet, const plume::kernels::KdeSettings& s,
                  plume::kernels::KdeBlocks& out) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// fp32 peak measured with an FMA loop on every hardware thread at once.
struct FmaPeak {
    std::string isa;  ///< "avx512", "avx2+fma" or "sse (mul+add)"
    double gflops = 0;
};
/// The widest FMA the CPU runs (AVX-512, then AVX2), and the SSE mul+add rate of the x86-64
/// baseline our kernels are compiled for; `seconds` per measurement.
std::vector<FmaPeak> measureFmaPeaks(double seconds);

}  // namespace plume::bench
