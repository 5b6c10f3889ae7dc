// SPDX-License-Identifier: MIT
// Everything a picture depends on besides the data: what the viewer can set and a scene file
// (JSON, docs/SCENE.md) stores. Plain values, no GL.
#pragma once
#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include "plume/render/Emphasis.h"

namespace plume::render {

enum class Shading { None, Phong, Gooch };
const char* shadingName(Shading s) noexcept;
/// "none", "phong", "gooch"; throws plume::Error listing them.
Shading parseShading(const std::string& name);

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
