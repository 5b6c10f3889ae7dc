// SPDX-License-Identifier: MIT
// One frame of any mode (issue 8), shared by `plume render` and `plume view`: one ViewSetup for
// every pass; geometry (spheres, points, highlight markers, and passes others add, e.g. the
// trajectory arrows) into a colour + depth layer (GeometryLayer.h); then, in volume mode, the
// raycaster stopping at the layer's depth; then the composition with image-space silhouettes
// (the 3x3 Laplacian of the linear depth, Silhouettes.h). GL-free header; needs a current
// OpenGL 4.5 core context (HeadlessRenderer, Headless.h, makes one).
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "plume/cache/BakedStep.h"
#include "plume/render/ColourMap.h"
#include "plume/render/GeometryLayer.h"
#include "plume/render/Image.h"
#include "plume/render/ParticleRenderer.h"
#include "plume/render/Scene.h"
#include "plume/render/VolumeRenderer.h"

namespace plume::render {

struct FrameStats {
    double uploadSeconds = 0;
    double geometrySeconds = 0;  ///< particles, markers, extra passes (CPU time to submit)
    double frameSeconds = 0;     ///< the whole frame incl. glFinish (render()) or submit (draw())
    std::size_t gpuBytes = 0;    ///< volume textures + particle buffers
};

/// A pass that draws opaque geometry into the layer bound for drawing (depth test on), with the
/// frame's ViewSetup: how the trajectory arrows join a frame in every mode.
using GeometryPass = std::function<void(const Scene&, const ViewSetup&, int width, int height)>;

class FrameRenderer {
  public:
    FrameRenderer();
    ~FrameRenderer();
    FrameRenderer(const FrameRenderer&) = delete;
    FrameRenderer& operator=(const FrameRenderer&) = delete;

    /// Uploads what the step carries: its density (volume), its particles when it has them.
    /// The volume is transient (VolumeRenderer::upload).
    void upload(const cache::BakedStep& step);
    /// The same, with the volume through VolumeRenderer::show: a step whose volume is still
    /// resident on the GPU is drawn without uploading it again (the viewer's path).
    void show(const cache::BakedStep& step);
    /// Per-particle highlight (ParticleRenderer::setHighlight): drawn larger and bright in the
    /// spheres and points modes, as sphere markers inside the volume in volume mode.
    void setHighlight(std::span<const std::uint8_t> mask);
    /// Per-particle ambient occlusion (0..255) for the spheres (ParticleRenderer::setOcclusion).
    void setOcclusion(std::span<const std::uint8_t> occlusion);
    /// The colour attribute is a vector's magnitude: the legend says |name| (what the commands
    /// know from the dataset's attributes).
    void setColourIsVector(bool vector);
    /// Adds a geometry pass drawn in every mode after the particles (e.g. ArrowRenderer).
    void addGeometryPass(GeometryPass pass);
    /// Counts the changes of what a frame draws besides its scene (uploads, highlights,
    /// occlusion, colour kind, passes): the viewer redraws an unchanged still frame only when
    /// this or the scene changed.
    std::uint64_t revision() const noexcept;

    /// The frame into the renderer's own target; then blitToCurrent() shows it.
    void draw(const Scene& scene, int width, int height, double densityReference);
    /// draw() + read back (+ the colour legend drawn into the picture when the scene has one).
    Image render(const Scene& scene, int width, int height, double densityReference);
    void blitToCurrent(int x, int y, int width, int height);
    /// The view every pass uses for `scene` at aspect w / h.
    ViewSetup view(const Scene& scene, double aspect) const;
    /// The box the camera frames in this mode (frame-relative) and the frame origin.
    void bounds(const Scene& scene, double lo[3], double hi[3], double origin[3]) const;

    /// The composition shader's edge test alone on a given window-depth image (w x h, GL rows
    /// bottom first, perspective planes near/far, threshold in world units): 1 where an edge.
    /// What the tests hold to depthEdges() (Silhouettes.h).
    std::vector<std::uint8_t> depthEdgesOnGpu(const std::vector<float>& windowDepth, int width,
                                              int height, double nearPlane, double farPlane,
                                              double threshold);

    VolumeRenderer& volume() noexcept;
    ParticleRenderer& particles() noexcept;
    const FrameStats& stats() const noexcept;

  private:
    void take(const cache::BakedStep& step, bool resident);
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// Draws the colour legend (label, bar, the range's ends and round ticks between them) into the
/// bottom right of `image`, its text scaled with the picture (ImageDraw.h textScale).
void drawLegend(Image& image, const ColourMap& map, const std::string& label, double lo, double hi);
/// Round numbers (1, 2, 2.5, 5 x 10^k apart) in [lo, hi], at most about `most` of them.
std::vector<double> legendTicks(double lo, double hi, int most);

}  // namespace plume::render
