// SPDX-License-Identifier: MIT
// The camera flags of `plume render` and `plume view` (issue 19): direction, zoom, distance,
// target, up, and which box frames the picture (the robust extent of the first step or of the
// whole range: one camera for every step either way).
#pragma once
#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "StepRange.h"
#include "plume/ingest/Dataset.h"
#include "plume/render/Scene.h"

namespace plume::cli {

struct CameraFlags {
    static constexpr std::size_t kFrameSamples = 32;
    std::string view, target, up, frame;
    std::optional<double> azimuth, elevation, zoom, distance;
    bool timeLabel = false, axes = false,
         outline = false;  ///< overlays (Overlays.h), on when given

    void add(CLI::App& command);
    /// Flags over the scene's camera. With no direction given (no --view, --azimuth, --elevation)
    /// and no scene file, a demo's own view (its file attribute PlumeView) is used. Throws
    /// plume::UsageError for a bad value.
    void apply(render::Scene& scene, const ingest::Dataset& dataset, bool fromSceneFile) const;
    /// Sets scene.camera.frame: the robust extent (ingest/Extent.h) of the file's first step, or
    /// with --frame range (or a file attribute PlumeFrame = range, as the demos have) the union
    /// over `range` (at most kFrameSamples steps spread evenly over it, each read once, positions
    /// only); grown by `pad` (the commands give half the kernel radius: the density's visible rim,
    /// the same in every mode). Steps that cannot be read are skipped; none readable leaves the
    /// frame unset.
    void frameScene(render::Scene& scene, const ingest::Dataset& dataset, const StepRange& range,
                    double pad) const;
};

}  // namespace plume::cli
