// SPDX-License-Identifier: MIT
// The interactive viewer (GLFW + Dear ImGui): plays a sequence through the streaming cache,
// never waiting on a bake, with the scene editable live.
#pragma once
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "plume/cache/DensityReference.h"
#include "plume/cache/ProductRequest.h"
#include "plume/cache/StepCache.h"
#include "plume/render/Scene.h"

namespace plume::render {

/// What a query (ingest/Query.h) found in one step: the viewer's query box lists it and
/// highlights the kept matches in the particle modes.
struct QueryMatches {
    std::size_t step = 0;
    std::size_t particles = 0;       ///< kept particles of the step: the mask's length
    std::vector<std::uint8_t> mask;  ///< ingest::highlightMask of the kept matches
    std::size_t matches = 0;         ///< kept rows that match
    std::size_t droppedMatches = 0;  ///< rows dropped at read (NaN/Inf position) that match
    std::vector<std::string> rows;   ///< one line per match, dropped ones first (at most 500)
};

/// The preview of a step (cache/Preview.h), made off the render thread while its exact bake is
/// on its way; nothing when the step needs none (its exact bake is on disk). Throws
/// plume::Error / IngestError naming the step.
using PreviewProvider = std::function<std::optional<cache::BakedStep>(std::size_t step)>;

/// Where the Screenshot button writes when ViewerOptions::screenshot is empty.
inline constexpr const char* defaultScreenshot = "plume-screenshot.png";

struct ViewerOptions {
    std::string title = "Plume";
    int width = 1280, height = 800;
    Scene scene;
    bool gradientBaked = false;  ///< else shading uses central differences (no rebake on toggle)
    bool play = false;           ///< start playing
    /// The bytes of uploaded volumes kept on the GPU (VolumeRenderer::show; on llvmpipe they are
    /// process memory): a step shown again while resident is not uploaded again. 0: one step.
    std::size_t gpuMemoryBudget = std::size_t(512) << 20;
    std::optional<std::size_t>
        startStep;  ///< where the playhead starts (inside the range); null: its first step
    std::size_t exitAfterFrames = 0;  ///< 0: until the window closes (tests and demos use N)
    /// Written when leaving after exitAfterFrames (and by the Screenshot button; empty: the button
    /// writes defaultScreenshot). A button that cannot write says why in the panel. On leaving,
    /// the viewer first waits (playback stopped) until the step under the playhead is shown.
    std::string screenshot;
    double screenshotWaitSeconds = 600;          ///< how long leaving waits for that step
    std::string sceneFile = "plume-scene.json";  ///< where "Save scene" writes
    /// Trajectory arrows of a step with given parameters (called off the render thread, one call
    /// at a time); empty: the arrows panel is not offered.
    std::function<cache::TrajectoryArrows(std::size_t, const cache::ArrowParams&)> arrows;
    double kernelRadius = 0;              ///< what the arrow defaults derive from
    std::vector<std::string> attributes;  ///< offered for colour and radius (NAME, NAME[k])
    /// What a scene asks of each step (render::productsFor, with what the command fixes).
    std::function<cache::ProductRequest(const Scene&)> products;
    /// When the scene comes to need other products than the running cache makes (the request
    /// sets differ: a switch to or from volume mode, another colour, radius or tensor attribute,
    /// AO on or off): returns the cache that makes them (the previous one may be destroyed;
    /// steps the viewer holds stay valid). Empty: such switches only change how the cached
    /// products are drawn.
    std::function<cache::StepCache&(const Scene&)> reopen;
    /// Runs a query on a step (called off the render thread, one call at a time; throws with a
    /// clear message for a bad query); empty: the query box is not offered.
    std::function<QueryMatches(std::size_t, const std::string&)> query;
    std::string initialQuery;  ///< run on the first step shown (the box starts open)
    /// Volume mode: the step under the playhead shows its preview until its exact bake arrives,
    /// marked on the picture with `previewLabel`; empty: no previews (--no-preview).
    PreviewProvider preview;
    std::string previewLabel = "PREVIEW";
    /// The time-to-first-picture harness (--first-picture-times): prints when the window opened,
    /// the first frame, the first preview and the exact step under the playhead were drawn,
    /// counted from `started`, and closes the window once the exact step is drawn.
    bool firstPictureTimes = false;
    std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
};

/// Opens the window and runs until it closes. Throws plume::Error when there is no display
/// (the message points to `plume render`) or no OpenGL 4.5 core context, and when the screenshot
/// written on leaving (exitAfterFrames) cannot be written, or its step failed or was not ready
/// within screenshotWaitSeconds (no file is written then).
void runViewer(cache::StepCache& initialSteps, cache::DensityReference& reference,
               const ViewerOptions& options);

}  // namespace plume::render
