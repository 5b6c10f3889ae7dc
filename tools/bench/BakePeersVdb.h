// SPDX-License-Identifier: MIT
// OpenVDB 10's point rasterizers as peers of the bake, behind plain C++17 types (no OpenVDB
// type, no std::span: BakePeersVdb.cpp is compiled as C++17 and includes this header).
#pragma once
#include <cstddef>
#include <memory>
#include <string>

namespace plume::bench {

/// What one peer bake produced, for the table and the sanity checks.
struct PeerRun {
    double seconds = 0;            ///< the bake itself, the tree / point grid build excluded
    std::size_t activeVoxels = 0;  ///< voxels the peer wrote (value != background)
    double maxValue = 0;           ///< largest value written (density), or 0
};

/// The particles as an OpenVDB PointDataGrid at the bake's voxel size (index space aligned
/// with ours: voxel (i, j, k) centred at (i, j, k) * h), and OpenVDB 10's rasterizers on it.
class VdbPoints {
  public:
    /// Builds the point index grid and the point data grid of `count` points at `xyz` (float
    /// triples), timed in buildSeconds().
    VdbPoints(const float* xyz, std::size_t count, double voxelSize);
    ~VdbPoints();
    VdbPoints(const VdbPoints&) = delete;
    VdbPoints& operator=(const VdbPoints&) = delete;

    double buildSeconds() const noexcept;
    /// FrustumRasterizer::rasterizeUniformDensity on a linear transform, RasterMode::ACCUMULATE,
    /// useRadius with radiusScale = r: each point adds (1 - d / r) to every voxel centre
    /// within r. Density only, no gradient.
    PeerRun frustumDensity(double radius) const;
    /// points::rasterizeSpheres: the narrow-band SDF (half width 3 voxels) of the union of
    /// spheres of radius r. A surface, not a density; no gradient.
    PeerRun sphereSdf(double radius) const;
    /// Names of what the two rasterizers compute, for the output.
    static std::string frustumNote();
    static std::string sdfNote();

  private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

}  // namespace plume::bench
