// SPDX-License-Identifier: MIT
// Everything a picture depends on besides the data: what the viewer can set and a scene file
// (JSON, docs/SCENE.md) stores. Plain values, no GL.
#pragma once
#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include "plume/cache/TrajectoryArrows.h"
#include "plume/render/Emphasis.h"

namespace plume::render {

enum class Shading { None, Phong, Gooch };
const char* shadingName(Shading s) noexcept;
/// "none", "phong", "gooch"; throws plume::Error listing them.
Shading parseShading(const std::string& name);

/// Trajectory arrows (first paper, sections 2.5 and 4.4): clustered pathlines over a window of
/// steps ending at the current one, drawn inside the volume. Absent values derive from the
/// kernel radius r (arrowParams, arrowWidth).
struct ArrowSettings {
    bool enabled = false;
    std::size_t window = 3;              ///< steps, >= 2
    std::optional<double> minLength;     ///< world units; null: r / 4
    std::optional<double> threshold;     ///< squared length; null: window * (r / 2)^2
    std::size_t minClusterSize = 8;
    std::optional<double> width;         ///< world units; null: r / 5
    double headSize = 3;                 ///< head length and width, in shaft widths
    std::array<double, 3> colour{0.62, 0.62, 0.62};
};
/// The clustering parameters `a` gives at kernel radius `radius`.
cache::ArrowParams arrowParams(const ArrowSettings& a, double radius);
/// The shaft width `a` gives at kernel radius `radius`.
double arrowWidth(const ArrowSettings& a, double radius);

/// An orbit camera around `target` (world units; empty: the volume's centre).
struct Camera {
    std::optional<std::array<double, 3>> target;
    double azimuthDeg = 30.0;    ///< about +z, from +x
    double elevationDeg = 20.0;  ///< above the xy plane
    double distance = 0.0;       ///< world units; 0: fit the volume (2.2 x its bounding radius)
    double fovDeg = 35.0;        ///< vertical field of view
    std::array<double, 3> up{0, 0, 1};
};

struct Scene {
    Camera camera;
    std::string colourMap = "viridis";
    EmphasisRange emphasis{0.0, 1.0, 0.5, 0.05};
    Shading shading = Shading::Phong;
    bool silhouettes = false;
    double silhouetteThreshold = 0.25;  ///< |n . v| below this inside the range: opaque black
    double rayStep = 1.0;               ///< in voxels; opacity is corrected to a 1-voxel step (docs/ACCURACY.md)
    bool emptySpaceSkipping = true;
    std::array<double, 3> background{1.0, 1.0, 1.0};
    std::array<double, 3> lightDirection{-0.4, -0.3, 0.85};  ///< towards the light, world space
    std::optional<double> densityReference;  ///< fixes the normalisation (raw density units)
    ArrowSettings arrows;

    /// True when the picture needs a gradient (shading or silhouettes): only then is one baked.
    bool needsGradient() const noexcept { return shading != Shading::None || silhouettes; }
};

/// Reads a scene file; keys absent keep their defaults. Throws plume::Error naming the file and
/// the key on a bad value or an unknown key.
Scene loadScene(const std::filesystem::path& path);
void saveScene(const Scene& scene, const std::filesystem::path& path);
std::string sceneToJson(const Scene& scene);
Scene sceneFromJson(const std::string& text, const std::string& where = "scene");

}  // namespace plume::render
