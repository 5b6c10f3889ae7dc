// SPDX-License-Identifier: MIT
#include "VolumeResident.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "BrickVolume.h"
#include "plume/Hash.h"

namespace plume::render {

gl::Texture volumeTexture(GLenum internal, int w, int h, int d, GLenum format, GLenum type,
                          const void* data, GLenum filter) {
    gl::Texture t = gl::createTexture(GL_TEXTURE_3D);
    glTextureStorage3D(t.get(), 1, internal, w, h, d);
    glTextureSubImage3D(t.get(), 0, 0, 0, 0, w, h, d, format, type, data);
    glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, GLint(filter));
    glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, GLint(filter));
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(t.get(), wrap, GL_CLAMP_TO_EDGE);
    return t;
}

std::vector<unsigned> VolumeResident::textureNames() const {
    std::vector<unsigned> names;
    for (const gl::Texture* t : {&page, &density, &gradient, &aoPage, &ao})
        if (*t) names.push_back(t->get());
    return names;
}

std::string residencyKey(const cache::BakedStep& s) {
    const cache::BrickVolume* b = s.bricks ? &*s.bricks : nullptr;
    std::uint64_t ao = 0;
    if (s.occlusion) {
        ao = fnv1a(s.occlusion->values.data(), s.occlusion->values.size());
        ao = fnv1a(s.occlusion->origins.data(),
                   s.occlusion->origins.size() * sizeof(s.occlusion->origins[0]), ao);
    }
    char key[320];
    std::snprintf(key, sizeof key,
                  "step %lld r %.17g k %.17g h %.17g max %.17g voxels %llu origin %.17g %.17g "
                  "%.17g form %s gradient %d preview %.17g ao %016llx",
                  static_cast<long long>(s.meta.step), s.meta.radius, s.meta.k, s.frame.voxelSize,
                  s.meta.maxDensity, static_cast<unsigned long long>(s.activeVoxels()),
                  s.frame.origin[0], s.frame.origin[1], s.frame.origin[2],
                  b ? cache::texelFormatName(b->format) : "blocks",
                  int(b ? !b->gradient.empty() : s.hasGradient), b ? b->opacityVoxel : 0.0,
                  static_cast<unsigned long long>(ao));
    return s.meta.source + " " + key;
}

VolumeStaging stageVolume(const cache::BakedStep& step) {
    VolumeStaging st;
    st.bricks = &bricksOf(step, st.built);
    const BrickVolume& v = *st.bricks;
    if (!v.empty()) {
        const std::size_t texels = v.texelCount();
        st.textureBytes = v.page.size() * 4 + texels * cache::texelBytes(v.format) +
                          (v.gradient.empty() ? 0 : texels * 12);
        // The page table twice (as baked and as packed) and eight parts' ranges a brick.
        st.hostBytes = 2 * v.page.size() * 4 + v.bricks * 8 * 2 * sizeof(float);
    }
    if (step.occlusion && !step.occlusion->empty()) {  // the AO grid as bricks (A as "density")
        const kernels::OcclusionGrid& g = *step.occlusion;
        cache::BakedStep a;
        a.blocks.origins = g.origins;
        a.blocks.density.resize(g.values.size());
        for (std::size_t i = 0; i < g.values.size(); ++i)
            a.blocks.density[i] = float(g.values[i]) / 255.0f;
        a.frame = g.frame;
        st.ao = buildBrickVolume(a);
        st.aoPage = packedPage(st.ao.page, st.ao.slots);
        st.textureBytes += st.ao.page.size() * 4 + st.ao.texelCount();
    }
    return st;
}

namespace {

void uploadDensity(VolumeResident& r, const BrickVolume& v) {
    r.blockLo = v.blockLo, r.pageDim = v.pageDim, r.atlasSize = v.atlasSize(), r.slots = v.slots;
    for (int a = 0; a < 3; ++a) {
        r.boxLo[a] = double(v.blockLo[std::size_t(a)]) * 8.0 * v.voxelSize;
        r.boxHi[a] =
            double(v.blockLo[std::size_t(a)] + v.pageDim[std::size_t(a)]) * 8.0 * v.voxelSize;
    }
    r.pagePacked = packedPage(v.page, v.slots);
    r.page = volumeTexture(GL_R32UI, v.pageDim[0], v.pageDim[1], v.pageDim[2], GL_RED_INTEGER,
                           GL_UNSIGNED_INT, r.pagePacked.data(), GL_NEAREST);
    const auto as = v.atlasSize();
    // The texels as they are: float, or UNORM codes that the shader scales by the unit.
    const bool f32 = v.format == cache::TexelFormat::F32, u16 = v.format == cache::TexelFormat::U16;
    const GLenum internal = f32 ? GL_R32F : u16 ? GL_R16 : GL_R8;
    const GLenum type = f32 ? GL_FLOAT : u16 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_BYTE;
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    r.density = volumeTexture(internal, as[0], as[1], as[2], GL_RED, type, v.texels(), GL_LINEAR);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    r.hasGradient = !v.gradient.empty();
    // Float32: |grad rho| in world units reaches 4e5 at 1e7 particles (rho 4545 over h = 0.012),
    // past half floats' 65504: RGBA16F turned those texels into Inf (black specks when shaded).
    if (r.hasGradient)
        r.gradient = volumeTexture(GL_RGB32F, as[0], as[1], as[2], GL_RGB, GL_FLOAT,
                                   v.gradient.data(), GL_LINEAR);
}

void uploadAo(VolumeResident& r, const cache::BakedStep& step, const VolumeStaging& st) {
    const BrickVolume& av = st.ao;
    const kernels::OcclusionGrid& g = *step.occlusion;
    r.aoBlockLo = av.blockLo, r.aoPageDim = av.pageDim, r.aoAtlasSize = av.atlasSize();
    r.aoVoxel = g.frame.voxelSize;
    for (int k = 0; k < 3; ++k)
        r.aoShift[k] = g.frame.origin[std::size_t(k)] - step.frame.origin[std::size_t(k)];
    r.aoPage = volumeTexture(GL_R32UI, av.pageDim[0], av.pageDim[1], av.pageDim[2], GL_RED_INTEGER,
                             GL_UNSIGNED_INT, st.aoPage.data(), GL_NEAREST);
    const auto as = av.atlasSize();
    r.ao =
        volumeTexture(GL_R8, as[0], as[1], as[2], GL_RED, GL_FLOAT, av.density.data(), GL_LINEAR);
}

}  // namespace

VolumeResident uploadVolume(const cache::BakedStep& step, const VolumeStaging& st) {
    const BrickVolume& v = *st.bricks;
    VolumeResident r;
    r.unit = v.unit;
    r.voxel = v.voxelSize;
    // A preview's coarser voxel: its samples are opaque as over the exact bake's voxels.
    r.opacityScale = v.opacityVoxel > 0 ? v.voxelSize / v.opacityVoxel : 1.0;
    for (int a = 0; a < 3; ++a) r.origin[a] = v.origin[std::size_t(a)];
    r.bricks = v.bricks;
    if (!v.empty()) {
        uploadDensity(r, v);
        r.pageHost = v.page;
        const auto t0 = std::chrono::steady_clock::now();
        r.partRanges = brickPartRanges(v);
        r.partRangesSeconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    r.hasAo = step.occlusion && !step.occlusion->empty();
    if (r.hasAo) uploadAo(r, step, st);
    r.textureBytes = st.textureBytes, r.hostBytes = st.hostBytes;
    gl::check("volume upload");
    return r;
}

void VolumeResidency::setBudget(std::size_t bytes) {
    mBudget = bytes;
    const std::size_t before = mLru.size();
    while (mLru.size() > 1 && this->bytes() > mBudget) evict(std::prev(mLru.end()));
#if defined(__GLIBC__)
    // A smaller budget: hand the freed textures' pages back (on llvmpipe they are heap memory,
    // which plume's allocator tuning otherwise keeps for reuse). Evictions for room are not
    // trimmed: the next upload reuses those pages at once (fresh pages cost it ~50 ms per
    // 7 MiB step in page faults on this VM, reused ones ~2 ms).
    if (mLru.size() < before) malloc_trim(0);
#else
    (void)before;
#endif
}

VolumeResident* VolumeResidency::find(const std::string& key) {
    if (key.empty()) return nullptr;
    const auto it = std::find_if(mLru.begin(), mLru.end(),
                                 [&](const VolumeResident& r) { return r.key == key; });
    if (it == mLru.end()) return nullptr;
    mLru.splice(mLru.begin(), mLru, it);
    // A transient step shown before it goes now: it is no longer the front.
    for (auto t = std::next(mLru.begin()); t != mLru.end();) {
        const auto next = std::next(t);
        if (t->key.empty()) evict(t);
        t = next;
    }
    return &mLru.front();
}

void VolumeResidency::makeRoom(std::size_t incoming) {
    for (auto t = mLru.begin(); t != mLru.end();) {
        const auto next = std::next(t);
        if (t->key.empty()) evict(t);
        t = next;
    }
    while (!mLru.empty() && bytes() + incoming > mBudget) evict(std::prev(mLru.end()));
}

VolumeResident& VolumeResidency::insert(VolumeResident resident) {
    mLru.push_front(std::move(resident));
    return mLru.front();
}

std::size_t VolumeResidency::bytes() const noexcept {
    std::size_t n = 0;
    for (const VolumeResident& r : mLru) n += r.bytes();
    return n;
}

std::size_t VolumeResidency::volumes() const noexcept {
    return std::size_t(std::count_if(mLru.begin(), mLru.end(),
                                     [](const VolumeResident& r) { return r.textureBytes > 0; }));
}

std::vector<unsigned> VolumeResidency::textureNames() const {
    std::vector<unsigned> names;
    for (const VolumeResident& r : mLru)
        for (const unsigned n : r.textureNames()) names.push_back(n);
    return names;
}

void VolumeResidency::evict(std::list<VolumeResident>::iterator it) {
    // Transient steps are not counted as evictions: they were never meant to stay.
    if (!it->key.empty()) ++mCounts.evictions;
    mCounts.texturesDeleted += it->textureNames().size();
    mLru.erase(it);  // the gl::Texture owners delete them (glDeleteTextures)
}

}  // namespace plume::render
