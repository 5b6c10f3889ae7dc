// SPDX-License-Identifier: MIT
// Draws a step's trajectory arrows (cache/TrajectoryArrows.h) as flat outlined arrows facing
// the viewer, into a caller's framebuffer with colour and depth attachments: the first pass of
// section 4.4, whose GeometryLayer the raycaster then stops its rays at. One instanced draw
// call for all arrows. GL-free header; needs a current OpenGL 4.5 core context.
#pragma once
#include <array>
#include <cstddef>
#include <memory>

#include "plume/cache/TrajectoryArrows.h"
#include "plume/render/GeometryLayer.h"
#include "plume/render/Scene.h"
#include "plume/render/VolumeRenderer.h"

namespace plume::render {

struct ArrowStyle {
    double width = 0;     ///< shaft width, world units (> 0)
    double headSize = 3;  ///< head length and width as multiples of the shaft width
    std::array<double, 3> colour{0.62, 0.62, 0.62};
    double outline = 0.22;  ///< outline width as a fraction of the shaft width
};

class ArrowRenderer {
  public:
    /// Throws plume::Error if the context is not OpenGL 4.5 core.
    ArrowRenderer();
    ~ArrowRenderer();
    ArrowRenderer(const ArrowRenderer&) = delete;
    ArrowRenderer& operator=(const ArrowRenderer&) = delete;

    /// Replaces the arrows (positions in the frame the volume uses).
    void upload(const cache::TrajectoryArrows& arrows);
    std::size_t arrows() const noexcept;
    /// Draws into the framebuffer bound for drawing, depth-tested, with `view` (viewFor() of the
    /// volume's scene and size): e.g. between GeometryTarget::begin() and end(). Leaves depth
    /// testing off again. Throws plume::Error for a width <= 0.
    void draw(const ViewSetup& view, const ArrowStyle& style);

  private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// The style `settings` gives at kernel radius `radius` (width, head, colour).
ArrowStyle arrowStyle(const ArrowSettings& settings, double radius);

/// The arrows pass of a frame: draws what `arrows` holds into `target` at width x height with
/// the camera `volume` uses for `scene` (its uploaded box), and returns the layer to hand to
/// `volume.render()` / `draw()` of the same scene and size.
GeometryLayer drawArrowLayer(ArrowRenderer& arrows, GeometryTarget& target,
                             const VolumeRenderer& volume, const Scene& scene,
                             const ArrowStyle& style, int width, int height);

}  // namespace plume::render
