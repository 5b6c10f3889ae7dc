// SPDX-License-Identifier: MIT
// The particle-drawing flags of `plume render` and `plume view` (issue 8); defined in
// RenderCommand.cpp.
#pragma once
#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "plume/render/Scene.h"

namespace plume::cli {

/// How particles are drawn (issue 8), shared by `plume render` and `plume view`: flags over the
/// scene file's `mode`, `particles` and `depthSilhouettes` keys.
struct ParticleFlags {
    std::string mode, colourBy, colourRange, radiusBy, tensor, shading;
    std::optional<double> sphereRadius, pointSize, depthThreshold;
    bool depthSilhouettes = false, noLegend = false;

    void add(CLI::App& command);
    /// Throws plume::Error for a bad value.
    void apply(render::Scene& scene) const;
};

}  // namespace plume::cli
