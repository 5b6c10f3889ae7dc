// SPDX-License-Identifier: MIT
// The volume textures of one uploaded step, and the LRU of them that VolumeRenderer keeps within
// its GPU budget (issue 15 item 3, `plume view --gpu-memory`): a looping or scrubbing viewer shows
// a step that is still resident without uploading it again. Private to render/; GL objects are
// made and deleted on the render thread only.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <list>
#include <string>
#include <vector>

#include "BrickParts.h"
#include "Gl.h"
#include "plume/cache/BakedStep.h"
#include "plume/cache/BrickVolume.h"

namespace plume::render {

/// One step's volume on the GPU and what its draw reads beside the textures.
struct VolumeResident {
    std::string key;  ///< residencyKey(); "" a transient step (gone when another is shown)
    gl::Texture page, density, gradient, aoPage, ao;  ///< 0: none (the draw binds blanks)
    bool hasGradient = false, hasAo = false;
    float unit = 1;  ///< density of a normalised texel of 1 (BrickVolume::unit)
    std::array<int, 3> blockLo{0, 0, 0}, pageDim{0, 0, 0}, atlasSize{1, 1, 1}, slots{0, 0, 0};
    double origin[3] = {0, 0, 0};
    double voxel = 1;
    double opacityScale = 1;  ///< the volume's voxel over the one its opacity is meant for
    double boxLo[3] = {0, 0, 0}, boxHi[3] = {0, 0, 0};
    std::array<int, 3> aoBlockLo{0, 0, 0}, aoPageDim{0, 0, 0}, aoAtlasSize{1, 1, 1};
    double aoVoxel = 1, aoShift[3] = {0, 0, 0};
    /// For the transfer-function-aware skipping: the page table (brick slot + 1), as uploaded
    /// (packedPage, without masks), and the ranges of the bricks' 4^3 parts (BrickParts.h), with
    /// the time they took at the upload.
    std::vector<std::uint32_t> pageHost, pagePacked;
    BrickPartRanges partRanges;
    double partRangesSeconds = 0;
    std::size_t bricks = 0;
    std::size_t textureBytes = 0;  ///< what its textures hold
    std::size_t hostBytes = 0;     ///< the page table and ranges kept on the host for the draw

    /// What it costs to keep resident: its textures (on llvmpipe, process memory) and host side.
    std::size_t bytes() const noexcept { return textureBytes + hostBytes; }
    /// The GL names of its textures (those it has).
    std::vector<unsigned> textureNames() const;
};

/// What identifies a step's textures: the step, its source and bake parameters, its form (brick
/// format, baked gradient, a preview's voxel) and its ambient occlusion (hashed: its parameters
/// are not in the metadata). Two steps with the same key upload the same textures.
std::string residencyKey(const cache::BakedStep& step);

/// The host-side work of an upload, done before any texture is made: the bricks (the step's
/// compact form as it is, or float bricks built now), the AO bricks, and the bytes it will take.
struct VolumeStaging {
    const cache::BrickVolume* bricks = nullptr;  ///< into `built` or the step
    cache::BrickVolume built, ao;
    std::vector<std::uint32_t> aoPage;  ///< packed
    std::size_t textureBytes = 0, hostBytes = 0;
    std::size_t bytes() const noexcept { return textureBytes + hostBytes; }
};
VolumeStaging stageVolume(const cache::BakedStep& step);
/// Makes the textures of a staged step (throws plume::Error on a GL error).
VolumeResident uploadVolume(const cache::BakedStep& step, const VolumeStaging& staged);

/// A 3D texture of w x h x d texels, clamped to the edge.
gl::Texture volumeTexture(GLenum internal, int w, int h, int d, GLenum format, GLenum type,
                          const void* data, GLenum filter);

/// What the residency did so far (VolumeRenderer::residency reports it).
struct ResidencyCounts {
    std::uint64_t evictions = 0;        ///< resident steps dropped for room or a smaller budget
    std::uint64_t texturesDeleted = 0;  ///< their textures, deleted (glDeleteTextures)
};

/// The resident steps, most recently shown first: the front is the step being drawn. Keeps their
/// bytes within the budget, except that the step being drawn always stays (alone, when it
/// exceeds the budget by itself). Budget 0: one step only.
class VolumeResidency {
  public:
    void setBudget(std::size_t bytes);  ///< evicts down to it now (the front stays)
    std::size_t budget() const noexcept { return mBudget; }
    /// The resident step of `key`, made the front; null when it is not resident.
    VolumeResident* find(const std::string& key);
    /// Drops transient steps and then the least recently shown until `incoming` more bytes fit
    /// (all of them when they cannot); then `insert` makes the incoming step the front.
    void makeRoom(std::size_t incoming);
    VolumeResident& insert(VolumeResident resident);
    const VolumeResident* front() const noexcept { return mLru.empty() ? nullptr : &mLru.front(); }
    std::size_t bytes() const noexcept;
    /// Resident steps that hold a volume (a step drawn without one is an entry of 0 bytes).
    std::size_t volumes() const noexcept;
    const ResidencyCounts& counts() const noexcept { return mCounts; }
    /// The GL names of every resident step's textures (tests: evicted ones are deleted).
    std::vector<unsigned> textureNames() const;

  private:
    void evict(std::list<VolumeResident>::iterator it);
    std::list<VolumeResident> mLru;
    std::size_t mBudget = 0;
    ResidencyCounts mCounts;
};

}  // namespace plume::render
