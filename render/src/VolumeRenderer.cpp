// SPDX-License-Identifier: MIT
#include "plume/render/VolumeRenderer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>

#include "BrickParts.h"
#include "BrickVolume.h"
#include "ColourMapTexture.h"
#include "Gl.h"
#include "RayBounds.h"
#include "ShaderPrograms.h"
#include "VolumeResident.h"
#include "VolumeTransfer.h"
#include "plume/Error.h"
#include "plume/render/ColourMap.h"

namespace plume::render {

using Clock = std::chrono::steady_clock;

struct VolumeRenderer::Impl {
    // The raycaster in variants (shaded or not, baked gradient or central differences, AO or
    // not), compiled on first use: see the note in shaders/volume.frag.
    std::map<unsigned, gl::Program> programs;
    const gl::Program* program = nullptr;  // the variant of the current draw
    gl::VertexArray vao;
    gl::Texture colourMap;
    std::string colourMapName;
    gl::RenderTarget target;  // colour, first-hit depth
    // The uploaded steps within the GPU budget (VolumeResident.h): the front is drawn; `blank`
    // stands in for the textures a step lacks (and for every one before the first upload).
    VolumeResidency residency;
    VolumeResident blank;
    GpuResidency counts;  // uploads and resident shows (the rest comes from `residency`)
    const VolumeResident* lastDrawn = nullptr;  // whose classification the page table carries
    RenderStats stats;
    // Pre-integration tables (issue 20) by colour map, emphasis and step: the viewer alternates
    // between the still and the moving step, so a few stay resident.
    std::map<std::string, gl::Texture> preintTables;
    GLuint preintCurrent = 0;
    // The classification the GPU's page table of the drawn step now carries (each entry's part
    // mask, BrickParts.h): cleared when another step is drawn.
    bool partSkipping = true;  // off: bricks skipped only whole (the benchmark's peer)
    std::string transparencyKey;
    // Ray bounds: the faces between sampled and skipped blocks, rasterised before the march.
    std::unique_ptr<RayBounds> rayBounds;
    bool useRayBounds = true;

    // `steps`: the ray step in the voxels the opacity is meant for (opacitySteps).
    GLuint preintTable(const Scene& scene, double steps) {
        char key[160];
        std::snprintf(key, sizeof key, "%s %.17g %.17g %.17g %.17g %.17g", scene.colourMap.c_str(),
                      scene.emphasis.rhoMin, scene.emphasis.rhoMax, scene.emphasis.alpha1,
                      scene.emphasis.alpha2, steps);
        auto it = preintTables.find(key);
        if (it == preintTables.end()) {
            const auto t0 = Clock::now();
            if (preintTables.size() >= 4) preintTables.clear();
            const PreintegrationTable t =
                buildPreintegrationTable(render::colourMap(scene.colourMap), scene.emphasis, steps);
            gl::Texture tex = gl::createTexture(GL_TEXTURE_2D);
            glTextureStorage2D(tex.get(), 1, GL_RGBA32F, t.n, t.n);
            glTextureSubImage2D(tex.get(), 0, 0, 0, t.n, t.n, GL_RGBA, GL_FLOAT, t.rgba.data());
            glTextureParameteri(tex.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
            glTextureParameteri(tex.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
            glTextureParameteri(tex.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
            glTextureParameteri(tex.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
            it = preintTables.emplace(key, std::move(tex)).first;
            stats.preintegrationSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
        }
        return it->second.get();
    }

    /// The step being drawn (the blank volume before the first upload).
    const VolumeResident& drawn() const { return residency.front() ? *residency.front() : blank; }
    /// A texture of the drawn step, or the blank one when it has none.
    GLuint texture(const gl::Texture VolumeResident::*which) const {
        const GLuint t = (drawn().*which).get();
        return t ? t : (blank.*which).get();
    }
    /// Makes `r` the drawn step: its classification and ray bounds are made at the next draw.
    void drawing(const VolumeResident& r) {
        transparencyKey.clear();
        stats.bricks = r.bricks;
        stats.gpuBytes = r.textureBytes;
        stats.transparentBricks = 0, stats.transparentParts = 0;
        stats.partRangesSeconds = r.partRangesSeconds;
    }

    // Marks the page entries of bricks the scene makes transparent (re-uploads the page table
    // only when the emphasis, the normalisation, the threshold or skipping changed).
    void classify(const Scene& scene, double invRef) {
        const VolumeResident& v = drawn();
        if (v.pageHost.empty()) return;
        const bool on = scene.emptySpaceSkipping;
        char key[160];
        std::snprintf(key, sizeof key, "%d %d %.17g %.17g %.17g %.17g %.17g %.17g", on ? 1 : 0,
                      partSkipping ? 1 : 0, scene.emphasis.rhoMin, scene.emphasis.rhoMax,
                      scene.emphasis.alpha1, scene.emphasis.alpha2, invRef, scene.skipOpacity);
        if (transparencyKey == key) return;
        transparencyKey = key;
        std::vector<std::uint8_t> masks;
        if (on) masks = transparentParts(v.partRanges, scene.emphasis, invRef, scene.skipOpacity);
        if (!partSkipping)
            for (std::uint8_t& mk : masks) mk = mk == kAllPartsTransparent ? mk : 0;
        const std::vector<std::uint32_t> marked = withPartMasks(
            v.pagePacked, v.pageHost, masks, stats.transparentBricks, stats.transparentParts);
        glTextureSubImage3D(v.page.get(), 0, 0, 0, 0, v.pageDim[0], v.pageDim[1], v.pageDim[2],
                            GL_RED_INTEGER, GL_UNSIGNED_INT, marked.data());
        // Without skipping the march samples every block of the box: the bounds are the box's
        // faces (the same pixels, and only those, run the shader: a fair peer).
        const double lattice[3] = {v.boxLo[0], v.boxLo[1], v.boxLo[2]};
        const SampledCells cells =
            on ? sampledCells(marked, v.pageDim, partSkipping)
               : sampledCells(std::vector<std::uint32_t>(marked.size(), 1u), v.pageDim, false);
        rayBounds->setFaces(cells.cells, cells.dim, lattice, cells.voxels * v.voxel);
        stats.rayBoundFaces = rayBounds->faces();
    }

    // The current variant's uniforms (gl::Program: a name ShaderPrograms.cpp does not declare
    // for the raycaster is an error).
    void uniform(const char* name, int v) { program->set(name, v); }
    void uniform(const char* name, float v) { program->set(name, v); }
    void uniform3(const char* name, float x, float y, float z) { program->set(name, x, y, z); }
    void uniform3i(const char* name, const std::array<int, 3>& v) { program->set(name, v); }
    const gl::Program& variant(bool shaded, bool withGradient, bool withAo, bool preintegrated,
                               bool silhouettes) {
        const unsigned key =
            shaders::volumeVariantKey(shaded, withGradient, withAo, preintegrated, silhouettes);
        auto it = programs.find(key);
        if (it == programs.end())
            it = programs.emplace(key, gl::Program(shaders::volumeProgram(key))).first;
        return it->second;
    }
};

VolumeRenderer::VolumeRenderer() : mImpl(std::make_unique<Impl>()) {
    if (epoxy_gl_version() < 45) throw plume::Error("the renderer needs OpenGL 4.5 core");
    mImpl->program =
        &mImpl->variant(false, false, false, false, false);  // compile errors show at construction
    GLuint vao = 0;
    glCreateVertexArrays(1, &vao);
    mImpl->vao = gl::VertexArray(vao);
    // An empty volume until the first upload.
    const float zero[3] = {0, 0, 0};
    const std::uint32_t none = 0;
    VolumeResident& b = mImpl->blank;
    b.page = volumeTexture(GL_R32UI, 1, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_INT, &none, GL_NEAREST);
    b.density = volumeTexture(GL_R32F, 1, 1, 1, GL_RED, GL_FLOAT, zero, GL_LINEAR);
    b.gradient = volumeTexture(GL_RGB32F, 1, 1, 1, GL_RGB, GL_FLOAT, zero, GL_LINEAR);
    b.aoPage = volumeTexture(GL_R32UI, 1, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_INT, &none, GL_NEAREST);
    b.ao = volumeTexture(GL_R8, 1, 1, 1, GL_RED, GL_FLOAT, zero, GL_LINEAR);
    mImpl->rayBounds = std::make_unique<RayBounds>();
    gl::check("renderer set-up");
}

VolumeRenderer::~VolumeRenderer() = default;

const RenderStats& VolumeRenderer::stats() const noexcept {
    return mImpl->stats;
}

void VolumeRenderer::setRayBounds(bool on) noexcept {
    mImpl->useRayBounds = on;
}

void VolumeRenderer::setPartSkipping(bool on) noexcept {
    mImpl->partSkipping = on;
}

RayBoundsCoverage VolumeRenderer::rayBoundsCoverage() const {
    return mImpl->stats.rayBounded ? mImpl->rayBounds->coverage() : RayBoundsCoverage{};
}

void VolumeRenderer::upload(const cache::BakedStep& step) {
    uploadAs(step, "");
}

bool VolumeRenderer::show(const cache::BakedStep& step) {
    Impl& m = *mImpl;
    // A step without a volume holds nothing worth keeping (the particle modes): transient.
    const std::string key = step.hasVolume() ? residencyKey(step) : "";
    if (const VolumeResident* r = m.residency.find(key)) {
        if (r != m.lastDrawn) m.drawing(*r), m.lastDrawn = r;
        m.stats.uploadSeconds = 0;
        ++m.counts.residentShows;
        return false;
    }
    uploadAs(step, key);
    return step.hasVolume();  // a step without one was drawn as nothing, not uploaded
}

void VolumeRenderer::uploadAs(const cache::BakedStep& step, const std::string& key) {
    const auto t0 = Clock::now();
    Impl& m = *mImpl;
    VolumeStaging staged = stageVolume(step);
    // Room first, then the textures: the evicted ones are deleted before the new ones exist.
    m.residency.makeRoom(staged.bytes());
    VolumeResident r = uploadVolume(step, staged);
    r.key = key;
    m.lastDrawn = &m.residency.insert(std::move(r));
    m.drawing(*m.lastDrawn);
    glFinish();
    m.stats.uploadSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    if (staged.bytes() > 0) {  // a step without a volume (the particle modes) uploads nothing
        ++m.counts.uploads;
        m.counts.uploadSeconds += m.stats.uploadSeconds;
    }
    const std::size_t budget = m.residency.budget();
    m.counts.overBudgetBytes = budget > 0 && staged.bytes() > budget ? staged.bytes() : 0;
}

void VolumeRenderer::setGpuBudget(std::size_t bytes) {
    mImpl->residency.setBudget(bytes);
}

GpuResidency VolumeRenderer::residency() const {
    const Impl& m = *mImpl;
    GpuResidency g = m.counts;
    g.budgetBytes = m.residency.budget();
    g.residentBytes = m.residency.bytes();
    g.residentSteps = m.residency.volumes();
    g.evictions = m.residency.counts().evictions;
    g.texturesDeleted = m.residency.counts().texturesDeleted;
    return g;
}

std::vector<unsigned> VolumeRenderer::residentTextures() const {
    return mImpl->residency.textureNames();
}

Image VolumeRenderer::render(const Scene& scene, int width, int height, double densityReference,
                             const GeometryLayer* layer) {
    const auto t0 = Clock::now();
    draw(scene, width, height, densityReference, layer);
    Image img{width, height,
              std::vector<std::uint8_t>(std::size_t(width) * std::size_t(height) * 4)};
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, mImpl->target.framebuffer());
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    gl::check("volume read-back");
    flipRows(img);  // GL rows run bottom to top; images top to bottom
    mImpl->stats.renderSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return img;
}

void VolumeRenderer::blitToCurrent(int x, int y, int width, int height) {
    Impl& m = *mImpl;
    GLint target = 0;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
    glBlitNamedFramebuffer(m.target.framebuffer(), GLuint(target), 0, 0, m.target.width(),
                           m.target.height(), x, y, x + width, y + height, GL_COLOR_BUFFER_BIT,
                           GL_LINEAR);
    gl::check("volume blit");
}

unsigned VolumeRenderer::firstHitTexture() const noexcept {
    return mImpl->target.framebuffer() ? mImpl->target.texture(1) : 0;
}

void VolumeRenderer::bounds(double lo[3], double hi[3], double origin[3]) const {
    const VolumeResident& v = mImpl->drawn();
    for (int a = 0; a < 3; ++a) lo[a] = v.boxLo[a], hi[a] = v.boxHi[a], origin[a] = v.origin[a];
}

void VolumeRenderer::draw(const Scene& scene, int width, int height, double densityReference,
                          const GeometryLayer* layer) {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
        throw plume::Error("image size " + std::to_string(width) + "x" + std::to_string(height) +
                           " is out of range");
    if (layer && (layer->width != width || layer->height != height || !layer->colourTexture ||
                  !layer->depthTexture))
        throw plume::Error("the geometry layer (" + std::to_string(layer->width) + "x" +
                           std::to_string(layer->height) + ") does not match the render size " +
                           std::to_string(width) + "x" + std::to_string(height));
    const auto t0 = Clock::now();
    Impl& m = *mImpl;
    updateColourMapTexture(m.colourMap, m.colourMapName, scene.colourMap);
    if (!m.target.matches(width, height))
        m.target =
            gl::RenderTarget("volume render target", width, height,
                             {{GL_COLOR_ATTACHMENT0, GL_RGBA8}, {GL_COLOR_ATTACHMENT1, GL_R32F}});
    const VolumeResident& v = m.drawn();
    const ViewSetup view =
        viewFor(scene, v.boxLo, v.boxHi, v.origin, double(width) / double(height));
    const bool ao = v.hasAo && scene.ambientOcclusion.enabled;
    m.program = &m.variant(scene.shading != Shading::None || scene.silhouettes, v.hasGradient, ao,
                           scene.preintegration, scene.silhouettes);
    const gl::Program& p = *m.program;
    p.setMatrix("uInvViewProj", view.invViewProj);
    p.setMatrix("uViewProj", view.viewProj);
    m.uniform("uFirstHitAlpha", 0.5f);
    m.uniform3("uEye", float(view.eye[0]), float(view.eye[1]), float(view.eye[2]));
    m.uniform("uPage", 0), m.uniform("uDensity", 1), m.uniform("uGradient", 2),
        m.uniform("uColourMap", 3);
    m.uniform3i("uBlockLo", v.blockLo), m.uniform3i("uPageDim", v.pageDim);
    m.uniform3("uAtlasSize", float(v.atlasSize[0]), float(v.atlasSize[1]), float(v.atlasSize[2]));
    m.uniform("uVoxel", float(v.voxel));
    m.uniform3("uBoxLo", float(v.boxLo[0]), float(v.boxLo[1]), float(v.boxLo[2]));
    m.uniform3("uBoxHi", float(v.boxHi[0]), float(v.boxHi[1]), float(v.boxHi[2]));
    const double ref = scene.densityReference.value_or(densityReference);
    const double invRef = ref > 0 && std::isfinite(ref) ? 1.0 / ref : 0.0;
    m.uniform("uInvReference", float(invRef * double(v.unit)));  // texel * unit / reference
    m.classify(scene, invRef);
    const double opacitySteps = scene.rayStep * v.opacityScale;
    // Each ray from its first sampled brick to its last (RayBounds.h; without skipping every
    // block of the box is sampled).
    m.stats.rayBounded = m.useRayBounds && !v.pageHost.empty() &&
                         m.rayBounds->draw(view, scene.camera.fovDeg, width, height);
    m.uniform("uHasBounds", m.stats.rayBounded ? 1 : 0);
    m.uniform("uRayBounds", 9);
    if (scene.preintegration) m.preintCurrent = m.preintTable(scene, opacitySteps);
    m.uniform("uPreint", 8);
    m.uniform("uPreintN", 256.0f);
    m.uniform("uJitter", scene.jitter ? 1 : 0);
    m.uniform("uRefine", scene.silhouetteRefine);
    p.set("uEmphasis", float(scene.emphasis.rhoMin), float(scene.emphasis.rhoMax),
          float(scene.emphasis.alpha1), float(scene.emphasis.alpha2));
    m.uniform("uShading", int(scene.shading));
    m.uniform("uSilhouettes", scene.silhouettes ? 1 : 0);
    m.uniform("uSilhouetteThreshold", float(scene.silhouetteThreshold));
    m.uniform("uStepVoxels", float(scene.rayStep));
    m.uniform("uOpacitySteps", float(opacitySteps));
    m.uniform("uSkipEmpty", scene.emptySpaceSkipping ? 1 : 0);
    m.uniform3("uBackground", float(scene.background[0]), float(scene.background[1]),
               float(scene.background[2]));
    const auto& l = scene.lightDirection;
    const double ll = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
    m.uniform3("uLight", float(l[0] / ll), float(l[1] / ll), float(l[2] / ll));
    m.uniform("uHasLayer", layer ? 1 : 0);
    m.uniform("uLayerColour", 4), m.uniform("uLayerDepth", 5);
    m.uniform("uHasAo", ao ? 1 : 0);
    m.uniform("uAoPage", 6), m.uniform("uAo", 7);
    m.uniform3i("uAoBlockLo", v.aoBlockLo), m.uniform3i("uAoPageDim", v.aoPageDim);
    m.uniform3("uAoAtlasSize", float(v.aoAtlasSize[0]), float(v.aoAtlasSize[1]),
               float(v.aoAtlasSize[2]));
    m.uniform("uAoVoxel", float(v.aoVoxel));
    m.uniform3("uAoShift", float(v.aoShift[0]), float(v.aoShift[1]), float(v.aoShift[2]));
    m.uniform("uAoStrength", float(scene.ambientOcclusion.strength));

    const gl::BindScope bound(
        m.target);  // the caller's framebuffer and viewport again after the draw
    // Bounded, without a geometry layer: only the pixels with a ray to march run the shader
    // (the bounds' stencil); the others keep the background and depth 1.
    const bool stencilled = m.stats.rayBounded && !layer;
    if (stencilled) {
        const float bg[4] = {float(scene.background[0]), float(scene.background[1]),
                             float(scene.background[2]), 1.0f};
        const float far[4] = {1, 0, 0, 0};
        glClearNamedFramebufferfv(m.target.framebuffer(), GL_COLOR, 0, bg);
        glClearNamedFramebufferfv(m.target.framebuffer(), GL_COLOR, 1, far);
        glNamedFramebufferTexture(m.target.framebuffer(), GL_DEPTH_STENCIL_ATTACHMENT,
                                  m.rayBounds->stencil(), 0);
        glEnable(GL_STENCIL_TEST);
        glStencilFunc(GL_EQUAL, 1, 0xff);
        glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
        glStencilMask(0);
    }
    glUseProgram(p.get());
    glBindTextureUnit(0, m.texture(&VolumeResident::page));
    glBindTextureUnit(1, m.texture(&VolumeResident::density));
    glBindTextureUnit(2, m.texture(&VolumeResident::gradient));
    glBindTextureUnit(3, m.colourMap.get());
    glBindTextureUnit(6, m.texture(&VolumeResident::aoPage));
    glBindTextureUnit(7, m.texture(&VolumeResident::ao));
    if (scene.preintegration) glBindTextureUnit(8, m.preintCurrent);
    glBindTextureUnit(9, m.stats.rayBounded ? m.rayBounds->texture() : 0);
    if (layer)
        glBindTextureUnit(4, layer->colourTexture), glBindTextureUnit(5, layer->depthTexture);
    glBindVertexArray(m.vao.get());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    if (stencilled) {
        glDisable(GL_STENCIL_TEST);
        glStencilMask(0xff);
        glNamedFramebufferTexture(m.target.framebuffer(), GL_DEPTH_STENCIL_ATTACHMENT, 0, 0);
    }
    if (layer) glBindTextureUnit(4, 0), glBindTextureUnit(5, 0);
    glUseProgram(0);
    gl::check("volume render");
    m.stats.renderSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace plume::render
