// SPDX-License-Identifier: MIT
// Everything a picture depends on besides the data: what the viewer can set and a scene file
// (JSON, docs/SCENE.md) stores. Plain values, no GL.
#pragma once
#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include "plume/cache/OcclusionParams.h"
#include "plume/cache/ParticleSet.h"
#include "plume/cache/TrajectoryArrows.h"
#include "plume/render/Emphasis.h"

namespace plume::render {

enum class Shading { None, Phong, Gooch };
const char* shadingName(Shading s) noexcept;
/// "none", "phong", "gooch"; throws plume::Error listing them.
Shading parseShading(const std::string& name);

/// What the picture shows: the density volume, the particles as sphere (or ellipsoid)
/// impostors, or as points.
enum class RenderMode { Volume, Spheres, Points };
const char* renderModeName(RenderMode m) noexcept;
/// "volume", "spheres", "points"; throws plume::Error listing them.
RenderMode parseRenderMode(const std::string& name);

/// How the colour range is found when none is fixed: from the step's 1st to 99th percentile (one
/// outlier does not make everything one colour), or its finite min and max.
enum class AutoRange { Percentiles, MinMax };

struct ParticleStyle;
/// How the legend names the range: "(fixed)", "(1st-99th percentile)", "(min-max)".
const char* colourRangeNote(const ParticleStyle& style) noexcept;

/// How particles are drawn in the spheres and points modes (issue 8).
struct ParticleStyle {
    double radius = 0;  ///< world units; 0: half the mean particle spacing, (V / N)^(1/3) / 2
    std::string radiusAttribute;  ///< per-particle radius (world units) instead of `radius`
    std::string colourAttribute;  ///< NAME, or NAME[k]; a vector's magnitude; "": one colour
    std::optional<std::array<double, 2>> colourRange;  ///< fixed; null: from the step (autoRange)
    AutoRange autoRange = AutoRange::Percentiles;
    std::string colourMap;        ///< "": the scene's colourMap
    std::string tensorAttribute;  ///< symmetric tensor (6 or 9 components): ellipsoids
    Shading shading = Shading::Phong;
    double pointSize = 3.0;                          ///< pixels, points mode
    bool legend = true;                              ///< colour bar with the range in the picture
    std::array<double, 3> colour{0.35, 0.55, 0.85};  ///< without a colour attribute
};

/// Image-space silhouettes (second paper, section 3.2): 3x3 Laplacian of the linear eye-space
/// depth, positive differences only; a pixel is an edge where the sum exceeds `threshold`
/// times the radius of the data's bounding sphere.
struct DepthSilhouettes {
    bool enabled = false;
    double threshold = 0.1;
};

/// Trajectory arrows (first paper, sections 2.5 and 4.4): clustered pathlines over a window of
/// steps ending at the current one, drawn inside the volume. Absent values derive from the
/// kernel radius r (arrowParams, arrowWidth).
struct ArrowSettings {
    bool enabled = false;
    std::size_t window = 3;           ///< steps, >= 2
    std::optional<double> minLength;  ///< world units; null: r / 4
    std::optional<double> threshold;  ///< squared length; null: window * (2 r)^2
    std::size_t minClusterSize = 20;
    std::optional<double> width;  ///< world units; null: r / 3
    double headSize = 3;          ///< head length and width, in shaft widths
    std::array<double, 3> colour{0.62, 0.62, 0.62};
};
/// The clustering parameters `a` gives at kernel radius `radius`.
cache::ArrowParams arrowParams(const ArrowSettings& a, double radius);
/// The shaft width `a` gives at kernel radius `radius`.
double arrowWidth(const ArrowSettings& a, double radius);

/// Ambient occlusion (issue 8, kernels/Occlusion.h): baked, cached and resident only when
/// `enabled`; the spheres sample it at their centres, the volume per ray sample.
struct AmbientOcclusion {
    bool enabled = false;
    int samples = 16;     ///< ray directions per AO voxel (1..1024)
    double distance = 0;  ///< ray length, world units; 0: the kernel radius r
    double strength =
        1;  ///< how far full occlusion darkens the colour (0..1); a render setting, no rebake
};

/// An axis-aligned box in world units.
struct Box {
    std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
    bool operator==(const Box&) const = default;
};

/// An orbit camera around `target` (world units; empty: the framed box's centre).
struct Camera {
    std::optional<std::array<double, 3>> target;
    double azimuthDeg = 30.0;    ///< about +z, from +x
    double elevationDeg = 20.0;  ///< above the xy plane
    double distance =
        0.0;            ///< world units; 0: fit the framed box (Framing.h), then divide by `zoom`
    double zoom = 1.0;  ///< > 1 nearer than the fit (only with distance 0)
    double fovDeg = 35.0;  ///< vertical field of view
    std::array<double, 3> up{0, 0, 1};
    /// The box the fit frames tightly (Framing.h): the data's robust extent, set by `plume render`
    /// and `plume view` (ingest/Extent.h), one box for every mode and every step. Null: the
    /// bounding sphere of what is drawn (the volume, or the particles). Not in scene files: it
    /// comes from the data.
    std::optional<Box> frame;
};

/// What a picture shows besides the data (Overlays.h); `plume view` starts with the time label
/// and the triad on.
struct Overlays {
    bool timeLabel = false;  ///< t and the step, top left
    bool axes = false;       ///< the x, y, z triad, bottom left
    bool outline = false;    ///< the framed box's edges
    bool operator==(const Overlays&) const = default;
};

/// While the camera moves (issue 20): the viewer draws at a coarser ray step and resolution, and
/// at full quality again as soon as it stops.
struct MotionQuality {
    bool enabled = true;
    double rayStep = 2.0;  ///< voxels, at least the scene's rayStep
    double scale = 0.5;    ///< of the viewer's render scale (0.1..1)
};

struct Scene {
    RenderMode mode = RenderMode::Volume;
    Overlays overlays;
    /// The step shown when the scene was saved (the viewer's playhead); `plume render --scene`
    /// and `plume view --scene` start there unless --step / --steps say otherwise.
    std::optional<std::size_t> step;
    ParticleStyle particles;
    DepthSilhouettes depthSilhouettes;
    Camera camera;
    std::string colourMap = "viridis";
    EmphasisRange emphasis{0.0, 1.0, 0.5, 0.05};
    Shading shading = Shading::Phong;
    bool silhouettes = false;
    double silhouetteThreshold = 0.25;  ///< |n . v| below this inside the range: opaque black
    double rayStep = 1.0;  ///< in voxels; opacity is corrected to a 1-voxel step (docs/ACCURACY.md)
    bool emptySpaceSkipping = true;
    /// With emptySpaceSkipping, bricks through which a ray can gather at most this opacity under
    /// the colour map and emphasis are skipped too (per-brick density range; 0: only bricks
    /// that are exactly transparent). docs/ACCURACY.md measures the price.
    double skipOpacity = 0.002;
    /// Pre-integrated classification (Engel et al. 2001): each ray segment's colour and opacity
    /// from a table of the transfer function's integral between its front and back density,
    /// instead of one point sample per step.
    bool preintegration = true;
    /// A per-pixel offset of the ray's sample lattice (the same every frame, so a still camera
    /// never shimmers): wood-grain rings become fine noise. Off: samples at the step's centres.
    /// Off by default: with pre-integration it measures a little below (docs/ACCURACY.md).
    bool jitter = false;
    /// Pre-integrated silhouettes: a segment near the silhouette condition is tested in this many
    /// parts with real samples (1..16; 1: the linear model between the samples only). Time grows
    /// with it on llvmpipe, which runs this code on every sample (docs/ACCURACY.md).
    int silhouetteRefine = 4;
    MotionQuality motion;
    std::array<double, 3> background{1.0, 1.0, 1.0};
    std::array<double, 3> lightDirection{-0.4, -0.3, 0.85};  ///< towards the light, world space
    std::optional<double> densityReference;  ///< fixes the normalisation (raw density units)
    ArrowSettings arrows;
    AmbientOcclusion ambientOcclusion;

    /// True when the picture needs the density grid (volume mode): only then is one baked.
    bool needsDensity() const noexcept { return mode == RenderMode::Volume; }
    /// True when the picture needs a gradient (volume shading or silhouettes): only then is one
    /// baked.
    bool needsGradient() const noexcept {
        return needsDensity() && (shading != Shading::None || silhouettes);
    }
    /// The particle product the picture draws from (spheres and points modes), or nullopt.
    std::optional<cache::ParticleRequest> particleRequest() const;
    /// The AO product the picture needs at kernel radius `radius` (r = k r0), or nullopt when AO
    /// is off. Spheres of the style's radius (or r0 / 2) set the extinction in both modes.
    std::optional<cache::OcclusionParams> occlusionRequest(double radius, double k) const;
};

/// The scene the viewer draws while the camera moves: the ray step at least motion.rayStep
/// (the scene itself when motion is off).
Scene whileMoving(const Scene& scene);

/// Reads a scene file; keys absent keep their defaults. Throws plume::Error naming the file and
/// the key on a bad value or an unknown key.
Scene loadScene(const std::filesystem::path& path);
/// Writes the scene as JSON (writeFileAtomically). Throws plume::Error
/// "cannot write the scene file PATH: REASON".
void saveScene(const Scene& scene, const std::filesystem::path& path);
std::string sceneToJson(const Scene& scene);
Scene sceneFromJson(const std::string& text, const std::string& where = "scene");

}  // namespace plume::render
