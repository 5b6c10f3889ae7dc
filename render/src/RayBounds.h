// SPDX-License-Identifier: MIT
// Ray bounds from proxy geometry (issue 20): the faces between the blocks the raycaster samples
// and those it skips (empty, or transparent under the scene's emphasis) are rasterised before
// the march into a (first entry, -last exit) target with GL_MIN blending, so each pixel's ray
// starts at its first sampled brick and ends after its last, and a pixel whose ray meets none
// does no loop at all. llvmpipe shades SIMD groups of pixels until the slowest ray ends, and a
// jump over a skipped block costs a whole loop iteration there: this shortens whole groups.
// The picture is the one the march draws without the bounds (shaders/volume.frag starts one
// sample early, in a skipped block, so the segment state is the same). The same pass marks
// the pixels with a ray in a stencil, which the march's pass tests: llvmpipe runs a fragment
// shader's loop body at least once per SIMD group, even a group with no lane inside the loop
// (and a discard does not leave the group early), but skips a group that fails the early
// stencil test, so the pixels without a ray cost nothing. Private to render/.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "Gl.h"
#include "plume/render/VolumeRenderer.h"

namespace plume::render {

/// The block faces between sampled and skipped blocks of a page table (x fastest; an entry 0 is
/// an empty block, one with the high bit set transparent; outside the table counts as skipped),
/// each as its lattice point (x | y << 10 | z << 20, block units from the table's first block)
/// and the axis it is normal to (<< 30). Throws plume::Error if the table does not match `dim`
/// or a side has more than 1022 blocks.
std::vector<std::uint32_t> boundaryFaces(const std::vector<std::uint32_t>& page,
                                         const std::array<int, 3>& dim);

class RayBounds {
  public:
    RayBounds();

    /// The faces of the page table the march now uses (boundaryFaces), and the table's first
    /// block corner and block size in frame-relative world units. A table with a side of more
    /// than 1022 blocks gets no bounds (draw() returns false).
    void setFaces(const std::vector<std::uint32_t>& page, const std::array<int, 3>& dim,
                  const double latticeOrigin[3], double blockSize);
    std::size_t faces() const noexcept { return mFaceCount; }

    /// Rasterises the bounds for `view` at width x height. False (nothing drawn) where they would
    /// be wrong: the eye within the near plane's reach of a sampled block, whose faces the near
    /// plane could clip.
    bool draw(const ViewSetup& view, double fovDeg, int width, int height);
    /// The last draw's RG32F target: (first entry, -last exit), ray distances from the eye;
    /// (3e38, 3e38) where the ray meets no sampled block.
    GLuint texture() const noexcept { return mBounds.get(); }
    /// The last draw's DEPTH24_STENCIL8 texture: stencil 1 where the ray meets a sampled block,
    /// else 0 (the depth is unused), to attach to the march's framebuffer.
    GLuint stencil() const noexcept { return mStencil.get(); }
    /// Reads the last draw's target back: how many of its pixels have a ray to march.
    RayBoundsCoverage coverage() const;

  private:
    void resize(int width, int height);

    gl::Program mProgram;
    gl::VertexArray mVao;
    gl::Buffer mFaces;
    std::size_t mFaceCount = 0;
    bool mUsable = false;
    gl::Texture mBounds, mStencil;
    gl::Framebuffer mFbo;
    int mWidth = 0, mHeight = 0;
    float mOrigin[3] = {0, 0, 0};
    float mBlockSize = 1;
    double mSampledLo[3] = {0, 0, 0}, mSampledHi[3] = {0, 0, 0};  // world box of sampled blocks
};

}  // namespace plume::render
