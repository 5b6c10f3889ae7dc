// SPDX-License-Identifier: MIT
#include "plume/ingest/BakePlan.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "plume/Bytes.h"
#include "plume/Error.h"
#include "plume/kernels/GridEstimate.h"
#include "plume/kernels/Kde.h"

namespace plume::ingest {

namespace {

std::vector<double> numbers(const std::string& list, const std::string& text) {
    std::vector<double> out;
    std::stringstream in(list);
    std::string item;
    while (std::getline(in, item, ',')) {
        std::size_t used = 0;
        double v = 0;
        try {
            v = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != item.size() || !std::isfinite(v))
            throw plume::UsageError("--seed-volume '" + text + "': '" + item +
                                    "' is not a finite number");
        out.push_back(v);
    }
    return out;
}

std::string formatNumber(double v) {
    std::ostringstream s;
    s.precision(6);
    s << v;
    return s.str();
}

}  // namespace

SeedRegion SeedRegion::parse(const std::string& text) {
    SeedRegion r;
    r.text = text;
    const std::string usage = " (expected a volume, box:x0,y0,z0,x1,y1,z1 or sphere:cx,cy,cz,r)";
    if (text.rfind("box:", 0) == 0) {
        const auto v = numbers(text.substr(4), text);
        if (v.size() != 6)
            throw plume::UsageError("--seed-volume '" + text + "': a box needs 6 numbers" + usage);
        r.shape = Shape::Box;
        r.volume = std::abs((v[3] - v[0]) * (v[4] - v[1]) * (v[5] - v[2]));
    } else if (text.rfind("sphere:", 0) == 0) {
        const auto v = numbers(text.substr(7), text);
        if (v.size() != 4)
            throw plume::UsageError("--seed-volume '" + text + "': a sphere needs 4 numbers" +
                                    usage);
        r.shape = Shape::Sphere;
        r.volume = 4.0 / 3.0 * std::numbers::pi * v[3] * v[3] * v[3];
    } else {
        const auto v = numbers(text, text);
        if (v.size() != 1)
            throw plume::UsageError("--seed-volume '" + text + "' is not understood" + usage);
        r.volume = v[0];
    }
    if (!(r.volume > 0) || !std::isfinite(r.volume))
        throw plume::Error("--seed-volume '" + text + "': the volume must be positive and finite" +
                           usage);
    return r;
}

namespace {

// A scale the bake can work at: finite, a normal double, and not below kMinScale (the backends
// take float coordinates in world units).
bool usableScale(double v) {
    return std::isfinite(v) && std::isnormal(v) && v >= kernels::kMinScale;
}

std::string whyUnusable(double v) {
    if (!std::isfinite(v)) return "not finite";
    if (!(v > 0)) return "not positive";
    if (!std::isnormal(v)) return "denormal (below double precision)";
    return "below " + formatNumber(kernels::kMinScale) +
           ", the smallest scale a bake works at (its coordinates are floats in world units)";
}

const char* axisName(int a) {
    return a == 0 ? "x" : a == 1 ? "y" : "z";
}

}  // namespace

kernels::KdeSettings BakePlan::settings(bool gradient) const {
    kernels::KdeSettings s{radius, voxelSize, gradient};
    s.maxBytes = maxGridBytes;
    s.limitFlag = limitFlag;
    return s;
}

BakePlan planBake(const Dataset& dataset, const BakePlanOptions& options) {
    if (!(options.k > 0) || !std::isfinite(options.k))
        throw plume::Error("--k " + formatNumber(options.k) + ": --k must be positive and finite");
    const std::string file = dataset.path().string();
    BakePlan plan;
    plan.k = options.k;
    plan.maxGridBytes = options.maxGridBytes;
    plan.limitFlag = options.limitFlag;
    // N: the first step with particles (a sequence may start empty).
    std::size_t first = dataset.stepCount();
    for (std::size_t i = 0; i < dataset.stepCount(); ++i)
        if (!dataset.step(i).problem && dataset.step(i).count > 0) {
            first = i;
            break;
        }
    if (first == dataset.stepCount() && !options.radius)
        throw plume::Error(file + ": no step has particles: nothing to bake");
    if (first > 0 && first < dataset.stepCount())
        plan.warnings.push_back("the kernel radius uses step " + std::to_string(first) +
                                ", the first with particles");
    plan.seedCount = first < dataset.stepCount() ? dataset.step(first).count : 0;

    // The first readable step's robust extent: the frame origin, and V when nothing else
    // gives it. One runaway particle stretches the bounds, not this box.
    if (first < dataset.stepCount())
        plan.extent = first == 0 ? dataset.firstStepExtent() : dataset.stepExtent(first);
    const Bounds& box = plan.extent.box;

    bool fromExtent = false;
    if (options.radius) {
        if (!usableScale(*options.radius))
            throw plume::Error("--radius " + formatNumber(*options.radius) +
                               ": the kernel radius is " + whyUnusable(*options.radius));
        plan.radius = *options.radius;
        plan.seedVolumeFrom = "radius given";
    } else {
        if (options.seedRegion) {
            plan.seedVolume = options.seedRegion->volume;
            plan.seedVolumeFrom = "user (" + options.seedRegion->text + ")";
            if (!std::isnormal(plan.seedVolume))
                throw plume::Error("--seed-volume '" + options.seedRegion->text + "': the volume " +
                                   formatNumber(plan.seedVolume) + " is " +
                                   whyUnusable(plan.seedVolume));
        } else if (const auto v = dataset.seedVolume()) {
            plan.seedVolume = *v;
            plan.seedVolumeFrom = "file";
            if (!(*v > 0) || !std::isfinite(*v) || !std::isnormal(*v))
                throw plume::Error(file + ": the recorded seeding volume (SeedVolume) is " +
                                   formatNumber(*v) + ", " + whyUnusable(*v) +
                                   ": give --seed-volume or --radius");
        } else {
            plan.seedVolume = box.volume();
            plan.seedVolumeFrom = "first step's extent";
            fromExtent = true;
            if (!(plan.seedVolume > 0) || !std::isnormal(plan.seedVolume))
                throw plume::Error(
                    file + ": the first step's extent " + boundsText(box) +
                    " has no usable volume (" + formatNumber(plan.seedVolume) +
                    ": flat, a single point, or below double precision) and the "
                    "file records no seeding volume: give --seed-volume or --radius");
            plan.warnings.push_back(
                "no seeding volume recorded: the first step's extent (the box holding its "
                "particles, " +
                std::string(plan.extent.outliers ? "outliers left out" : "here its bounding box") +
                "; V = " + formatNumber(plan.seedVolume) +
                ") stands in; for a spherical seeding region this makes r about 24% larger "
                "(the box of a sphere is 6/pi its volume); --seed-volume sets it");
        }
        plan.radius = kernels::kernelRadius(plan.seedVolume, plan.seedCount, plan.k);
        if (!usableScale(plan.radius))
            throw plume::Error(file + ": the radius rule gives r = " + formatNumber(plan.radius) +
                               " (k = " + formatNumber(plan.k) +
                               ", V = " + formatNumber(plan.seedVolume) + " from " +
                               plan.seedVolumeFrom + ", N = " + std::to_string(plan.seedCount) +
                               "), " + whyUnusable(plan.radius) + ": raise --k, or give --radius");
    }
    if (plan.extent.outliers)
        plan.warnings.push_back("step " + std::to_string(first) + ": " +
                                plan.extent.warning(fromExtent
                                                        ? "the radius rule and the grid frame"
                                                        : "the grid frame"));

    if (options.voxelSize) {
        if (!usableScale(*options.voxelSize))
            throw plume::Error("--voxel " + formatNumber(*options.voxelSize) +
                               ": the voxel size is " + whyUnusable(*options.voxelSize));
        plan.voxelSize = *options.voxelSize;
    } else {
        if (!(options.voxelsPerRadius > 0) || !std::isfinite(options.voxelsPerRadius))
            throw plume::Error("--voxel r/" + formatNumber(options.voxelsPerRadius) +
                               ": N must be positive and finite");
        plan.voxelSize = plan.radius / options.voxelsPerRadius;
        if (!usableScale(plan.voxelSize))
            throw plume::Error("h = r/" + formatNumber(options.voxelsPerRadius) + " = " +
                               formatNumber(plan.voxelSize) + " (r = " + formatNumber(plan.radius) +
                               ", " + plan.seedVolumeFrom + ") is " + whyUnusable(plan.voxelSize) +
                               ": raise the radius (--radius, --k) or give --voxel");
    }
    const double h = plan.voxelSize, perRadius = plan.radius / h;
    if (h > plan.radius)
        plan.warnings.push_back(
            "the voxel size exceeds the kernel radius: particles fall between "
            "voxel centres and the density is badly undersampled");

    // The bulk of the cloud must fit one grid frame (+-2^23 voxels around its centre).
    const std::string voxelFlag =
        options.voxelSize ? "--voxel"
                          : "--voxel (now r/" + formatNumber(options.voxelsPerRadius) + ")";
    for (int a = 0; a < 3; ++a) {
        const double voxels = (box.size()[a] + 2.0 * plan.radius) / h;
        if (!(voxels <= kernels::kMaxSpanVoxels))
            throw plume::Error(file + ": the first step's extent is " +
                               formatNumber(box.size()[a]) + " wide along " + axisName(a) + ", " +
                               formatNumber(voxels) + " voxels of h = " + formatNumber(h) +
                               " with the kernel's reach: more than a grid holds (" +
                               formatNumber(kernels::kMaxSpanVoxels) + "): coarsen " + voxelFlag);
    }

    // The first step's grid, bounded before anything is baked.
    const glm::dvec3 span = plan.extent.full.size();
    plan.estimate = kernels::estimateGrid(double(plan.extent.count), {span.x, span.y, span.z},
                                          plan.radius, h, false);
    if (plan.maxGridBytes > 0 && plan.estimate.bytes > plan.maxGridBytes)
        plan.gridProblem =
            (file + ": the first step's grid would need up to " + formatBytes(plan.estimate.bytes) +
             " (" + formatNumber(plan.estimate.blocks) + " blocks of 8^3 voxels: " +
             std::to_string(plan.extent.count) + " particles at r/h = " + formatNumber(perRadius) +
             "), more than the limit of " + formatBytes(plan.maxGridBytes) + ": raise " +
             plan.limitFlag + " or coarsen " + voxelFlag);
    if (!plan.gridProblem.empty() && !options.deferGridCheck) throw plume::Error(plan.gridProblem);
    if (perRadius >= 64)
        plan.warnings.push_back(
            "h = r/" + formatNumber(perRadius) +
            ": fine voxels cost (r/h)^3: each particle's kernel "
            "covers " +
            formatNumber(4.0 / 3.0 * std::numbers::pi * perRadius * perRadius * perRadius) +
            " voxels, and the first step's grid may need up to " +
            formatBytes(plan.estimate.bytes) +
            " (4x with the gradient); r/4 to r/16 is the usual range (--voxel)");

    if (!box.empty()) {
        const glm::dvec3 c = box.centre();
        for (int a = 0; a < 3; ++a) plan.frameOrigin[std::size_t(a)] = std::round(c[a] / h) * h;
    }
    return plan;
}

void bakeInput(const glm::dvec3& origin, std::span<const float> offsets, const BakePlan& plan,
               std::vector<float>& xyz) {
    const std::size_t n = offsets.size() / 3;
    xyz.resize(3 * n);
    // The step's origin relative to the frame, in double; the offsets are already small.
    const double d[3] = {origin.x - plan.frameOrigin[0], origin.y - plan.frameOrigin[1],
                         origin.z - plan.frameOrigin[2]};
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t a = 0; a < 3; ++a)
            xyz[3 * i + a] = float(d[a] + double(offsets[3 * i + a]));
}

void bakeInput(const ParticleStep& step, const BakePlan& plan, std::vector<float>& xyz) {
    bakeInput(step.origin, step.offsets, plan, xyz);
}

}  // namespace plume::ingest
