// SPDX-License-Identifier: MIT
#include "SceneFlags.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "Commands.h"
#include "plume/Error.h"
#include "plume/render/ColourMap.h"

namespace plume::cli {

namespace {

render::EmphasisRange parseEmphasis(const std::string& text) {
    double v[4];
    char c1 = 0, c2 = 0, c3 = 0, extra = 0;
    std::istringstream in(text);
    if (!(in >> v[0] >> c1 >> v[1] >> c2 >> v[2] >> c3 >> v[3]) || c1 != ',' || c2 != ',' ||
        c3 != ',' || (in >> extra))
        throw plume::UsageError("--emphasis '" + text + "': expected rhoMin,rhoMax,alpha1,alpha2");
    for (double x : v)
        if (!(x >= 0 && x <= 1))
            throw plume::Error("--emphasis '" + text + "': every value must lie in [0, 1]");
    if (v[0] > v[1]) throw plume::Error("--emphasis '" + text + "': rhoMin exceeds rhoMax");
    return {v[0], v[1], v[2], v[3]};
}

std::array<double, 2> parseRange(const std::string& text) {
    double a = 0, b = 0;
    char c = 0, extra = 0;
    std::istringstream in(text);
    if (!(in >> a >> c >> b) || c != ',' || (in >> extra) || !std::isfinite(a) ||
        !std::isfinite(b) || !(a < b))
        throw plume::UsageError("--colour-range '" + text +
                                "': expected MIN,MAX with MIN < MAX, percentiles or minmax");
    return {a, b};
}

std::string number(double v) {
    std::ostringstream out;
    out << v;
    return out.str();
}

/// `value` of `flag` within [lo, hi] (NaN refused), else plume::Error naming the flag.
template <class T>
T inRange(const char* flag, T value, T lo, T hi, const char* unit = "") {
    if (!(value >= lo && value <= hi))
        throw plume::Error(std::string(flag) + " must lie in [" + number(lo) + ", " + number(hi) +
                           "]" + unit);
    return value;
}

}  // namespace

void VolumeFlags::add(CLI::App& cmd) {
    cmd.add_option("--colour-map,--colormap", colourMap,
                   "viridis, magma, inferno, plasma, coolwarm, greys");
    cmd.add_option("--shading", shading, "none, phong or gooch");
    cmd.add_option("--emphasis", emphasis, "Range of emphasis rhoMin,rhoMax,alpha1,alpha2 (eq. 3)");
    cmd.add_flag("--silhouettes", silhouettes, "Silhouettes inside the range of emphasis");
    cmd.add_flag("--no-silhouettes", noSilhouettes, "No silhouettes");
    cmd.add_option("--ray-step", rayStep, "Ray step in voxels (opacity is corrected for it)");
    cmd.add_flag("--no-skip", noSkip, "No empty-space skipping (for comparisons)");
    cmd.add_option("--skip-opacity", skipOpacity,
                   "Also skip bricks through which a ray gathers less opacity than this (0: only "
                   "transparent ones)");
    cmd.add_flag("--no-preintegration", noPreintegration,
                 "Point samples instead of pre-integrated segments");
    cmd.add_flag("--jitter", jitter, "A per-pixel offset of the ray's samples (fixed: no shimmer)");
    cmd.add_flag("--no-jitter", noJitter, "No per-pixel offset of the ray's samples");
    cmd.add_option("--silhouette-refine", silhouetteRefine,
                   "Parts a segment near a silhouette is tested in, with real samples (1..16)");
    cmd.add_flag("--moving", moving,
                 "The picture the viewer draws while the camera moves (scene key motion)");
    cmd.add_flag("--arrows", arrows, "Trajectory arrows (scene key arrows, docs/SCENE.md)");
    cmd.add_flag("--ambient-occlusion", ao,
                 "Ambient occlusion (scene key ambientOcclusion, docs/SCENE.md)");
    cmd.add_option("--density-reference", reference,
                   "Fix the density normalisation (raw density units)");
}

void VolumeFlags::apply(render::Scene& scene) const {
    if (!colourMap.empty()) (void)render::colourMap(colourMap), scene.colourMap = colourMap;
    if (!shading.empty()) scene.shading = render::parseShading(shading);
    if (!emphasis.empty()) scene.emphasis = parseEmphasis(emphasis);
    if (silhouettes) scene.silhouettes = true;
    if (noSilhouettes) scene.silhouettes = false;
    if (rayStep) scene.rayStep = inRange("--ray-step", *rayStep, 0.01, 16.0, " voxels");
    if (noSkip) scene.emptySpaceSkipping = false;
    if (skipOpacity) scene.skipOpacity = inRange("--skip-opacity", *skipOpacity, 0.0, 1.0);
    if (noPreintegration) scene.preintegration = false;
    if (jitter) scene.jitter = true;
    if (noJitter) scene.jitter = false;
    if (silhouetteRefine)
        scene.silhouetteRefine = inRange("--silhouette-refine", *silhouetteRefine, 1, 16);
    if (moving) scene = render::whileMoving(scene);
    if (arrows) scene.arrows.enabled = true;
    if (ao) scene.ambientOcclusion.enabled = true;
    if (reference) scene.densityReference = *reference;
}

/// The particle flags `plume render` and `plume view` share (issue 8).
void ParticleFlags::add(CLI::App& cmd) {
    cmd.add_option("--mode", mode, "volume, spheres or points");
    cmd.add_option(
        "--colour-by,--color-by", colourBy,
        "Particle attribute that drives the colour (NAME, NAME[k]; a vector's magnitude)");
    cmd.add_option("--colour-range,--color-range", colourRange,
                   "Colour range: MIN,MAX (fixed), percentiles (the step's 1st to 99th, the "
                   "default) or minmax");
    cmd.add_option("--sphere-radius", sphereRadius,
                   "Sphere radius, world units (default: half the mean particle spacing)");
    cmd.add_option("--radius-by", radiusBy, "Per-particle radius attribute (world units)");
    cmd.add_option("--tensor", tensor,
                   "Symmetric tensor attribute (6 or 9 components): ellipsoids");
    cmd.add_option("--particle-shading", shading, "none, phong or gooch for spheres");
    cmd.add_option("--point-size", pointSize, "Point size in pixels (points mode)");
    cmd.add_flag("--depth-silhouettes", depthSilhouettes,
                 "Image-space silhouettes (Laplacian of the linear depth)");
    cmd.add_option("--depth-threshold", depthThreshold,
                   "Silhouette threshold, fraction of the data's bounding radius");
    cmd.add_flag("--no-legend", noLegend, "No colour legend in the picture");
}

void ParticleFlags::apply(render::Scene& scene) const {
    if (!mode.empty()) scene.mode = render::parseRenderMode(mode);
    if (!colourBy.empty()) scene.particles.colourAttribute = colourBy;
    if (colourRange == "percentiles" || colourRange == "minmax") {
        scene.particles.colourRange.reset();
        scene.particles.autoRange =
            colourRange == "minmax" ? render::AutoRange::MinMax : render::AutoRange::Percentiles;
    } else if (!colourRange.empty()) {
        scene.particles.colourRange = parseRange(colourRange);
    }
    if (sphereRadius) {
        if (!(*sphereRadius > 0 && std::isfinite(*sphereRadius)))
            throw plume::Error("--sphere-radius must be positive");
        scene.particles.radius = *sphereRadius;
    }
    if (!radiusBy.empty()) scene.particles.radiusAttribute = radiusBy;
    if (!tensor.empty()) scene.particles.tensorAttribute = tensor;
    if (!shading.empty()) scene.particles.shading = render::parseShading(shading);
    if (pointSize)
        scene.particles.pointSize = inRange("--point-size", *pointSize, 1.0, 64.0, " pixels");
    if (depthSilhouettes) scene.depthSilhouettes.enabled = true;
    if (depthThreshold)
        scene.depthSilhouettes.threshold = inRange("--depth-threshold", *depthThreshold, 0.0, 10.0);
    if (noLegend) scene.particles.legend = false;
    // Not silently ignored (issue 19): the volume is coloured by density alone for now.
    if (!colourBy.empty() && scene.mode == render::RenderMode::Volume)
        printWarnings({"--colour-by " + colourBy +
                       " is not supported in volume mode yet (the volume is coloured by "
                       "its density); --mode spheres or points colours the particles by it"});
}

}  // namespace plume::cli
