// SPDX-License-Identifier: MIT
// Opaque geometry drawn before the volume (trajectory arrows, sphere impostors) and composited
// *inside* it: the raycaster stops each ray at the geometry's depth and blends the geometry's
// colour behind what the ray accumulated (first paper, section 4.4). GL-free header.
//
// The contract, for every pass that draws into a layer:
//  - colour: RGBA8, premultiplied alpha, cleared to (0, 0, 0, 0): alpha 0 where no geometry;
//  - depth: DEPTH_COMPONENT32F window depth in [0, 1] (glDepthRange default), cleared to 1;
//  - both of the volume's render-target size, drawn with ViewSetup::viewProj of the same
//    viewFor() call the volume uses (frame-relative world coordinates), glViewport(0, 0, w, h).
// Where depth < 1 the ray ends at the world point that depth unprojects to; where depth is 1 the
// layer colour (usually alpha 0) sits in front of the background.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

namespace plume::render {

/// Names of GL textures (GLuint) holding a layer; owned by whoever drew it (e.g. GeometryTarget).
struct GeometryLayer {
    unsigned colourTexture = 0;  ///< RGBA8, premultiplied, alpha 0 where empty
    unsigned depthTexture = 0;   ///< DEPTH_COMPONENT32F, 1 where empty
    int width = 0, height = 0;   ///< must equal the volume's render size
};

/// A layer read back to the CPU (rows bottom to top, as GL stores them): what the CPU reference
/// raycaster composites, so tests hold the GPU path to it.
struct GeometryLayerPixels {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;  ///< premultiplied
    std::vector<float> depth;        ///< window depth, 1 where empty
};

/// A framebuffer with a colour and a depth texture meeting the contract above. Needs a current
/// OpenGL 4.5 core context; create, use and destroy it on that context's thread.
class GeometryTarget {
  public:
    GeometryTarget();
    ~GeometryTarget();
    GeometryTarget(const GeometryTarget&) = delete;
    GeometryTarget& operator=(const GeometryTarget&) = delete;

    /// (Re)allocates at width x height when the size changed, binds the framebuffer for drawing,
    /// sets the viewport and clears colour to 0 and depth to 1. Throws plume::Error when the
    /// framebuffer is incomplete.
    void begin(int width, int height);
    /// Binds the framebuffer that was bound before begin() and restores the viewport.
    void end();
    /// The GL framebuffer name (to draw into it without begin(), e.g. a second pass).
    unsigned framebuffer() const noexcept;
    GeometryLayer layer() const noexcept;
    /// Reads colour and depth back (glFinish included).
    GeometryLayerPixels readBack() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

}  // namespace plume::render
