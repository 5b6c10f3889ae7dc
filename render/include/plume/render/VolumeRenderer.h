// SPDX-License-Identifier: MIT
// The volume raycaster, one for the window and the headless path: upload a baked step, render a
// scene into an image. GL-free header; needs a current OpenGL 4.5 core context (headless:
// HeadlessRenderer, Headless.h, makes one).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "plume/cache/BakedStep.h"
#include "plume/render/GeometryLayer.h"
#include "plume/render/Image.h"
#include "plume/render/Scene.h"

namespace plume::render {

struct RenderStats {
    double uploadSeconds = 0;
    double renderSeconds = 0;  ///< draw + glFinish + read back
    std::size_t gpuBytes = 0;  ///< textures of the uploaded step
    std::size_t bricks = 0;
    /// Bricks the last draw skipped as transparent under its colour map and emphasis
    /// (Scene::skipOpacity), besides the empty blocks.
    std::size_t transparentBricks = 0;
    double preintegrationSeconds = 0;  ///< the last pre-integration table built
    /// Ray bounds (issue 20): whether the last draw started and ended each ray at the faces of
    /// the bricks it samples (only with skipping), and how many faces those are.
    bool rayBounded = false;
    std::size_t rayBoundFaces = 0;
    /// The 4^3 parts the last draw skipped as transparent inside bricks not skipped whole.
    std::size_t transparentParts = 0;
    double partRangesSeconds = 0;  ///< of uploadSeconds: the parts' ranges (BrickParts.h)
};

/// The volumes kept on the GPU (issue 15 item 3, `plume view --gpu-memory`): what the viewer's
/// cache panel and its exit line report.
struct GpuResidency {
    std::size_t budgetBytes = 0;    ///< VolumeRenderer::setGpuBudget; 0: one step only
    std::size_t residentBytes = 0;  ///< textures + the host side of their draws, all resident steps
    std::size_t residentSteps = 0;  ///< those holding a volume
    std::uint64_t uploads = 0;      ///< volumes uploaded (upload(), show() of one not resident)
    double uploadSeconds = 0;       ///< all of them together
    std::uint64_t residentShows = 0;    ///< show()s drawn from resident textures: no upload
    std::uint64_t evictions = 0;        ///< resident steps dropped for room
    std::uint64_t texturesDeleted = 0;  ///< their textures (and transient steps'), deleted
    /// The last upload's bytes when they exceed the budget alone (it is resident alone, over the
    /// budget); 0 when it fits or the budget is 0.
    std::size_t overBudgetBytes = 0;
};

/// The last draw's ray bounds, read back (VolumeRenderer::rayBoundsCoverage).
struct RayBoundsCoverage {
    std::size_t pixels = 0;   ///< of the picture
    std::size_t marched = 0;  ///< whose ray meets a sampled brick (the others do no loop)
};

/// The view a scene gives on a volume: everything in frame-relative world units.
/// Geometry passes (GeometryLayer.h) draw with `viewProj`, so they see exactly the volume's camera.
struct ViewSetup {
    double eye[3];
    float invViewProj[16];  ///< column-major
    float viewProj[16];  ///< column-major, the inverse of invViewProj (glm::perspective, GL clip z)
    float view[16];      ///< column-major world-to-eye (glm::lookAt)
    double nearPlane = 0, farPlane = 0;  ///< of the projection, world units from the eye
};
/// Camera placement for `scene` around the box [lo, hi] (frame-relative), aspect = w / h.
ViewSetup viewFor(const Scene& scene, const double lo[3], const double hi[3],
                  const double frameOrigin[3], double aspect);
/// The camera distance that fits the box (what `camera.distance = 0` means).
double fitDistance(const Scene& scene, const double lo[3], const double hi[3], double aspect);

class VolumeRenderer {
  public:
    /// Uses the current context; throws plume::Error if it is not OpenGL 4.5 core.
    VolumeRenderer();
    ~VolumeRenderer();
    VolumeRenderer(const VolumeRenderer&) = delete;
    VolumeRenderer& operator=(const VolumeRenderer&) = delete;

    /// Uploads the step (density, gradient when it has one, AO) and draws it from now on; it is
    /// transient: its textures go when another step is shown or uploaded.
    void upload(const cache::BakedStep& step);
    /// The viewer's path: draws the step from now on, from its resident textures when a step of
    /// the same key (the step, its source, bake parameters, form and AO) is still resident, else
    /// uploads it and keeps it resident, evicting the least recently shown steps (their textures
    /// deleted) so that the resident bytes stay within the GPU budget. A step over the budget by
    /// itself is still uploaded, alone (GpuResidency::overBudgetBytes says so). Returns whether
    /// it uploaded.
    bool show(const cache::BakedStep& step);
    /// The bytes show() keeps resident (evicts down to it now; the drawn step stays). 0: one step.
    void setGpuBudget(std::size_t bytes);
    GpuResidency residency() const;
    /// The GL names of every resident texture (tests: an evicted step's names are deleted).
    std::vector<unsigned> residentTextures() const;
    /// Renders at width x height; `densityReference` normalises rho (rho_hat = rho / ref, clamped).
    /// With a `layer` (GeometryLayer.h, of the same size) each ray stops at the layer's depth and
    /// the layer's colour is blended behind what it accumulated; null: no geometry.
    Image render(const Scene& scene, int width, int height, double densityReference,
                 const GeometryLayer* layer = nullptr);
    /// Same picture into the renderer's own framebuffer, no read-back (the viewer's path);
    /// then blitToCurrent() copies it into the framebuffer bound for drawing.
    void draw(const Scene& scene, int width, int height, double densityReference,
              const GeometryLayer* layer = nullptr);
    void blitToCurrent(int x, int y, int width, int height);
    /// The last draw's first-hit depth (GL texture, R32F window depth: where the accumulated
    /// opacity first reached 0.5, else the geometry layer's depth, else 1), for image-space
    /// silhouettes over the volume. 0 before the first draw.
    unsigned firstHitTexture() const noexcept;
    /// The uploaded volume's box (frame-relative world units) and the frame origin.
    void bounds(double lo[3], double hi[3], double origin[3]) const;
    const RenderStats& stats() const noexcept;
    /// Ray bounds from proxy geometry (on by default; only with Scene::emptySpaceSkipping): off
    /// draws the same picture by marching from the box's entry (the benchmark's and the tests'
    /// peer).
    void setRayBounds(bool on) noexcept;
    /// Skipping the transparent 4^3 parts of a brick (on by default, with
    /// Scene::emptySpaceSkipping): off skips bricks only whole (the benchmark's peer).
    void setPartSkipping(bool on) noexcept;
    /// The last bounded draw's coverage (reads the bounds back: for tests and benchmarks);
    /// zeros when the last draw was not bounded.
    RayBoundsCoverage rayBoundsCoverage() const;

  private:
    void uploadAs(const cache::BakedStep& step, const std::string& key);
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// The CPU reference of the same raycast in double precision (slow: small images only), with the
/// same ray stop and blend at a geometry layer's depth when `layer` is given.
/// `stats`, when given, counts what the march did (the tests' proof that skipping skips).
struct ReferenceStats {
    std::size_t samples = 0;            ///< density samples taken inside non-skipped bricks
    std::size_t transparentJumps = 0;   ///< jumps over bricks classified transparent
    std::size_t transparentBricks = 0;  ///< bricks classified transparent
    std::size_t partJumps = 0;          ///< jumps over transparent 4^3 parts of other bricks
    std::size_t transparentParts = 0;   ///< such parts classified transparent
};
Image renderReference(const cache::BakedStep& step, const Scene& scene, int width, int height,
                      double densityReference, const GeometryLayerPixels* layer = nullptr,
                      ReferenceStats* stats = nullptr);

}  // namespace plume::render
