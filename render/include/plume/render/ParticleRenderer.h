// SPDX-License-Identifier: MIT
// The particles themselves (issue 8): sphere or ellipsoid impostors ray-cast in the fragment
// shader with exact depth, or plain points, colour-mapped by an attribute: one draw call for all
// particles (never one per particle). Glyphs are point sprites (one vertex each: llvmpipe shades
// vertices on one thread) unless some are too large for a point, then instanced quads read from
// storage buffers draw those. GL-free header; needs a current OpenGL 4.5 core context.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "plume/cache/ParticleSet.h"
#include "plume/render/Scene.h"
#include "plume/render/VolumeRenderer.h"

namespace plume::render {

struct ParticleStats {
    std::size_t particles = 0, highlighted = 0;
    std::size_t gpuBytes = 0;  ///< storage buffers of the uploaded set
    double uploadSeconds = 0;
};

/// The 1st and 99th percentiles of the finite `values` (an even sample of at most 2^16 of them);
/// `minMax` when there are fewer than two or the two coincide.
std::array<float, 2> colourPercentiles(const std::vector<float>& values,
                                       std::array<float, 2> minMax);

class ParticleRenderer {
  public:
    /// Compiles the programs; throws plume::Error if the context is not OpenGL 4.5 core.
    ParticleRenderer();
    ~ParticleRenderer();
    ParticleRenderer(const ParticleRenderer&) = delete;
    ParticleRenderer& operator=(const ParticleRenderer&) = delete;

    /// Replaces the particles (clears highlight and occlusion).
    void upload(const cache::ParticleSet& set);
    /// One value per uploaded particle, nonzero = highlighted (drawn larger, in the highlight
    /// colour, in every mode); empty: none. Throws plume::Error when the size does not match.
    void setHighlight(std::span<const std::uint8_t> mask);
    /// Ambient occlusion per uploaded particle, sampled at its centre, 0 (open) .. 255 (fully
    /// occluded), as kernels::occlusionAtPoints gives it: the spheres' ambient and diffuse terms
    /// are multiplied by 1 - occlusion / 255. Empty: none. Throws on a size mismatch.
    void setOcclusion(std::span<const std::uint8_t> occlusion);

    /// Draws into the framebuffer bound for drawing (depth test and depth writes on; the caller
    /// cleared it), with `view.viewProj`, as spheres/ellipsoids or points by `scene.mode`.
    /// `highlightsOnly`: only the highlighted particles, as sphere markers (the volume mode's).
    void draw(const Scene& scene, const ViewSetup& view, int width, int height,
              bool highlightsOnly = false);

    /// The global sphere radius the scene gives (world units).
    double radius(const Scene& scene) const noexcept;
    /// The colour range in use: the scene's, else the uploaded step's 1st to 99th percentile
    /// (AutoRange::Percentiles) or its finite min and max (AutoRange::MinMax).
    std::array<double, 2> colourRange(const Scene& scene) const noexcept;
    /// Bounds of the uploaded positions padded by the radius (frame-relative); false when empty.
    bool bounds(const Scene& scene, double lo[3], double hi[3]) const noexcept;
    std::size_t count() const noexcept;
    bool hasColour() const noexcept;
    const ParticleStats& stats() const noexcept;
    /// Whether the last draw needed instanced quads for glyphs too large for a point sprite
    /// (a close-up); otherwise every glyph was a sprite (one vertex per particle).
    bool usedQuads() const noexcept;
    /// Every glyph as an instanced quad (the sprites' alternative), for benchmarks and tests.
    void setForceQuads(bool quads) noexcept;

  private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

}  // namespace plume::render
