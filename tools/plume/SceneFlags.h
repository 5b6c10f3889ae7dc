// SPDX-License-Identifier: MIT
// The scene flags `plume render` and `plume view` share: how the volume is drawn (VolumeFlags)
// and how particles are drawn (ParticleFlags, issue 8), each over the scene file's keys.
#pragma once
#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "plume/render/Scene.h"

namespace plume::cli {

/// The volume's look and the effects: colour map, shading, range of emphasis, silhouettes, ray
/// step, skipping, pre-integration, jitter, arrows, AO, the density normalisation.
struct VolumeFlags {
    std::string colourMap, shading, emphasis;
    std::optional<double> rayStep, reference, skipOpacity;
    bool silhouettes = false, noSilhouettes = false, noSkip = false, arrows = false, ao = false;
    bool noPreintegration = false, jitter = false, noJitter = false, moving = false;
    std::optional<int> silhouetteRefine;

    void add(CLI::App& command);
    /// Throws plume::UsageError for a malformed value, plume::Error for one out of range.
    void apply(render::Scene& scene) const;
};

/// How particles are drawn (issue 8): flags over the scene file's `mode`, `particles` and
/// `depthSilhouettes` keys.
struct ParticleFlags {
    std::string mode, colourBy, colourRange, radiusBy, tensor, shading;
    std::optional<double> sphereRadius, pointSize, depthThreshold;
    bool depthSilhouettes = false, noLegend = false;

    void add(CLI::App& command);
    /// Throws plume::Error for a bad value.
    void apply(render::Scene& scene) const;
};

}  // namespace plume::cli
