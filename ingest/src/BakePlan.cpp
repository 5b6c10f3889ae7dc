// SPDX-License-Identifier: MIT
#include "plume/ingest/BakePlan.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "plume/Error.h"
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
            throw plume::Error("--seed-volume '" + text + "': '" + item + "' is not a finite number");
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
        if (v.size() != 6) throw plume::Error("--seed-volume '" + text + "': a box needs 6 numbers" + usage);
        r.shape = Shape::Box;
        r.volume = std::abs((v[3] - v[0]) * (v[4] - v[1]) * (v[5] - v[2]));
    } else if (text.rfind("sphere:", 0) == 0) {
        const auto v = numbers(text.substr(7), text);
        if (v.size() != 4) throw plume::Error("--seed-volume '" + text + "': a sphere needs 4 numbers" + usage);
        r.shape = Shape::Sphere;
        r.volume = 4.0 / 3.0 * std::numbers::pi * v[3] * v[3] * v[3];
    } else {
        const auto v = numbers(text, text);
        if (v.size() != 1) throw plume::Error("--seed-volume '" + text + "' is not understood" + usage);
        r.volume = v[0];
    }
    if (!(r.volume > 0) || !std::isfinite(r.volume))
        throw plume::Error("--seed-volume '" + text + "': the volume must be positive and finite" + usage);
    return r;
}

BakePlan planBake(const Dataset& dataset, const BakePlanOptions& options) {
    if (!(options.k > 0) || !std::isfinite(options.k))
        throw plume::Error("--k must be positive and finite");
    BakePlan plan;
    plan.k = options.k;
    // N: the first step with particles (a sequence may start empty).
    std::size_t first = dataset.stepCount();
    for (std::size_t i = 0; i < dataset.stepCount(); ++i)
        if (!dataset.step(i).problem && dataset.step(i).count > 0) {
            first = i;
            break;
        }
    if (first == dataset.stepCount() && !options.radius)
        throw plume::Error(dataset.path().string() + ": no step has particles: nothing to bake");
    if (first > 0 && first < dataset.stepCount())
        plan.warnings.push_back("the kernel radius uses step " + std::to_string(first) +
                                ", the first with particles");
    plan.seedCount = first < dataset.stepCount() ? dataset.step(first).count : 0;

    // The first readable step's bounds: the frame origin, and V when nothing else gives it.
    Bounds bounds;
    if (first < dataset.stepCount())
        bounds = first == 0 ? dataset.firstStepBounds() : dataset.readStep(first).bounds;

    if (options.radius) {
        if (!(*options.radius > 0) || !std::isfinite(*options.radius))
            throw plume::Error("--radius must be positive and finite");
        plan.radius = *options.radius;
        plan.seedVolumeFrom = "radius given";
    } else {
        if (options.seedRegion) {
            plan.seedVolume = options.seedRegion->volume;
            plan.seedVolumeFrom = "user (" + options.seedRegion->text + ")";
        } else if (const auto v = dataset.seedVolume()) {
            plan.seedVolume = *v;
            plan.seedVolumeFrom = "file";
        } else {
            plan.seedVolume = bounds.volume();
            plan.seedVolumeFrom = "first step's bounding box";
            if (!(plan.seedVolume > 0))
                throw plume::Error(dataset.path().string() +
                                   ": the first step's bounding box has no volume (flat or a single "
                                   "point) and the file records no seeding volume: give "
                                   "--seed-volume or --radius");
            plan.warnings.push_back(
                "no seeding volume recorded: the first step's bounding box (" +
                formatNumber(plan.seedVolume) +
                ") stands in; for a spherical seeding region this makes r about 24% larger "
                "(the box of a sphere is 6/pi its volume); --seed-volume sets it");
        }
        plan.radius = kernels::kernelRadius(plan.seedVolume, plan.seedCount, plan.k);
    }
    if (!(plan.radius > 0) || !std::isfinite(plan.radius))
        throw plume::Error(dataset.path().string() + ": no usable kernel radius");

    if (options.voxelSize) {
        if (!(*options.voxelSize > 0) || !std::isfinite(*options.voxelSize))
            throw plume::Error("--voxel must be positive and finite");
        plan.voxelSize = *options.voxelSize;
    } else {
        plan.voxelSize = plan.radius / options.voxelsPerRadius;
    }
    if (plan.voxelSize > plan.radius)
        plan.warnings.push_back("the voxel size exceeds the kernel radius: particles fall between "
                                "voxel centres and the density is badly undersampled");

    if (!bounds.empty()) {
        const glm::dvec3 c = bounds.centre();
        for (int a = 0; a < 3; ++a)
            plan.frameOrigin[std::size_t(a)] = std::round(c[a] / plan.voxelSize) * plan.voxelSize;
    }
    return plan;
}

void bakeInput(const ParticleStep& step, const BakePlan& plan, std::vector<float>& xyz) {
    const std::size_t n = step.count();
    xyz.resize(3 * n);
    // The step's origin relative to the frame, in double; the offsets are already small.
    const double d[3] = {step.origin.x - plan.frameOrigin[0], step.origin.y - plan.frameOrigin[1],
                         step.origin.z - plan.frameOrigin[2]};
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t a = 0; a < 3; ++a)
            xyz[3 * i + a] = float(d[a] + double(step.offsets[3 * i + a]));
}

}  // namespace plume::ingest
