// SPDX-License-Identifier: MIT
// The interactive viewer (GLFW + Dear ImGui): plays a sequence through the streaming cache,
// never waiting on a bake, with the scene editable live.
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "plume/cache/DensityReference.h"
#include "plume/cache/StepCache.h"
#include "plume/render/Scene.h"

namespace plume::render {

struct ViewerOptions {
    std::string title = "Plume";
    int width = 1280, height = 800;
    Scene scene;
    bool gradientBaked = false;     ///< else shading uses central differences (no rebake on toggle)
    bool play = false;              ///< start playing
    std::size_t exitAfterFrames = 0;  ///< 0: until the window closes (tests and demos use N)
    std::string screenshot;         ///< written when leaving (and by the Screenshot button)
    std::string sceneFile = "plume-scene.json";  ///< where "Save scene" writes
    /// Trajectory arrows of a step with given parameters (called off the render thread, one call
    /// at a time); empty: the arrows panel is not offered.
    std::function<cache::TrajectoryArrows(std::size_t, const cache::ArrowParams&)> arrows;
    double kernelRadius = 0;  ///< what the arrow defaults derive from
    std::vector<std::string> attributes;  ///< offered for colour and radius (NAME, NAME[k])
    /// When the scene comes to need other products than the running cache makes (a switch to or
    /// from volume mode, another colour, radius or tensor attribute): returns the cache that
    /// makes them (the previous one may be destroyed; steps the viewer holds stay valid). Empty:
    /// such switches only change how the cached products are drawn.
    std::function<cache::StepCache&(const Scene&)> reopen;
};

/// Opens the window and runs until it closes. Throws plume::Error when there is no display
/// (the message points to `plume render`) or no OpenGL 4.5 core context.
void runViewer(cache::StepCache& initialSteps, cache::DensityReference& reference, const ViewerOptions& options);

}  // namespace plume::render
