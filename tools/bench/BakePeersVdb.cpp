// SPDX-License-Identifier: MIT
// OpenVDB 10's own point rasterizers as peers of the bake. Compiled as C++17 (its
// PointRasterizeFrustum.h does not build in C++20 with GCC 12 + oneTBB 2021.8) and the only
// file of the benchmark that includes OpenVDB: it alone takes minutes to compile.
#include <chrono>

#include <openvdb/openvdb.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/points/PointRasterizeFrustum.h>
#include <openvdb/points/PointRasterizeSDF.h>
#include <openvdb/tools/Count.h>
#include <openvdb/tools/PointIndexGrid.h>

#include "BakePeersVdb.h"

namespace plume::bench {

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

PeerRun describe(const openvdb::FloatGrid& grid, double seconds, bool density) {
    PeerRun run;
    run.seconds = seconds;
    run.activeVoxels = std::size_t(grid.activeVoxelCount());
    if (density && run.activeVoxels)
        run.maxValue = double(openvdb::tools::minMax(grid.tree()).max());
    return run;
}

}  // namespace

struct VdbPoints::Impl {
    openvdb::math::Transform::Ptr transform;
    openvdb::points::PointDataGrid::Ptr points;
    double buildSeconds = 0;
};

VdbPoints::VdbPoints(const float* xyz, std::size_t count, double voxelSize) : mImpl(new Impl) {
    openvdb::initialize();
    const double t0 = now();
    // Index space as ours: voxel (i, j, k) is centred at (i, j, k) * h.
    mImpl->transform = openvdb::math::Transform::createLinearTransform(voxelSize);
    std::vector<openvdb::Vec3f> positions(count);
    for (std::size_t i = 0; i < positions.size(); ++i)
        positions[i] = openvdb::Vec3f(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    const openvdb::points::PointAttributeVector<openvdb::Vec3f> list(positions);
    const auto index = openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(
        list, *mImpl->transform);
    mImpl->points = openvdb::points::createPointDataGrid<openvdb::points::NullCodec,
                                                         openvdb::points::PointDataGrid>(
        *index, list, *mImpl->transform);
    mImpl->buildSeconds = now() - t0;
}

VdbPoints::~VdbPoints() = default;

double VdbPoints::buildSeconds() const noexcept {
    return mImpl->buildSeconds;
}

PeerRun VdbPoints::frustumDensity(double radius) const {
    openvdb::points::FrustumRasterizerSettings settings(*mImpl->transform);
    settings.useRadius = true;             // no "pscale" attribute: every point has radius
    settings.radiusScale = float(radius);  // radiusScale, in world units
    settings.velocityMotionBlur = false;
    settings.threaded = true;
    openvdb::points::FrustumRasterizer<openvdb::points::PointDataGrid> rasterizer(settings);
    openvdb::points::PointDataGrid::ConstPtr points = mImpl->points;
    rasterizer.addPoints(points);
    const double t0 = now();
    const openvdb::FloatGrid::Ptr density =
        rasterizer.rasterizeUniformDensity(openvdb::points::RasterMode::ACCUMULATE);
    return describe(*density, now() - t0, true);
}

PeerRun VdbPoints::sphereSdf(double radius) const {
    const double t0 = now();
    const openvdb::FloatGrid::Ptr sdf = openvdb::points::rasterizeSpheres(*mImpl->points, radius);
    return describe(*sdf, now() - t0, false);
}

std::string VdbPoints::frustumNote() {
    return "FrustumRasterizer::rasterizeUniformDensity, ACCUMULATE, useRadius: sum of (1 - d/r) "
           "over points within r (a cone, not eq. 1), float, no gradient";
}

std::string VdbPoints::sdfNote() {
    return "rasterizeSpheres: narrow-band SDF (half width 3 voxels) of the union of spheres of "
           "radius r; writes only the band, no density, no gradient";
}

}  // namespace plume::bench
