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
    gl::Texture page, density, gradient, colourMap;
    std::string colourMapName;
    gl::RenderTarget target;  // colour, first-hit depth
    // The uploaded step.
    bool hasGradient = false;
    float unit = 1;  // density of a normalised texel of 1 (BrickVolume::unit)
    std::array<int, 3> blockLo{0, 0, 0}, pageDim{0, 0, 0}, atlasSize{1, 1, 1};
    double origin[3] = {0, 0, 0};
    double voxel = 1;
    double opacityScale = 1;  // the volume's voxel over the one its opacity is meant for
    double boxLo[3] = {0, 0, 0}, boxHi[3] = {0, 0, 0};
    // The step's ambient occlusion (issue 8), when it has one: bricks of its own, R8.
    gl::Texture aoPage, ao;
    bool hasAo = false;
    std::array<int, 3> aoBlockLo{0, 0, 0}, aoPageDim{0, 0, 0}, aoAtlasSize{1, 1, 1};
    double aoVoxel = 1, aoShift[3] = {0, 0, 0};
    RenderStats stats;
    // Pre-integration tables (issue 20) by colour map, emphasis and step: the viewer alternates
    // between the still and the moving step, so a few stay resident.
    std::map<std::string, gl::Texture> preintTables;
    GLuint preintCurrent = 0;
    // Transfer-function-aware skipping: the page table (brick slot + 1) and as uploaded
    // (packedPage), the ranges of the bricks' 4^3 parts, and the classification the GPU's page
    // table now carries (each entry's part mask, BrickParts.h).
    std::vector<std::uint32_t> pageHost, pagePacked;
    BrickPartRanges partRanges;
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

    // Marks the page entries of bricks the scene makes transparent (re-uploads the page table
    // only when the emphasis, the normalisation, the threshold or skipping changed).
    void classify(const Scene& scene, double invRef) {
        if (pageHost.empty()) return;
        const bool on = scene.emptySpaceSkipping;
        char key[160];
        std::snprintf(key, sizeof key, "%d %d %.17g %.17g %.17g %.17g %.17g %.17g", on ? 1 : 0,
                      partSkipping ? 1 : 0, scene.emphasis.rhoMin, scene.emphasis.rhoMax,
                      scene.emphasis.alpha1, scene.emphasis.alpha2, invRef, scene.skipOpacity);
        if (transparencyKey == key) return;
        transparencyKey = key;
        std::vector<std::uint8_t> masks;
        if (on) masks = transparentParts(partRanges, scene.emphasis, invRef, scene.skipOpacity);
        if (!partSkipping)
            for (std::uint8_t& mk : masks) mk = mk == kAllPartsTransparent ? mk : 0;
        const std::vector<std::uint32_t> marked = withPartMasks(
            pagePacked, pageHost, masks, stats.transparentBricks, stats.transparentParts);
        glTextureSubImage3D(page.get(), 0, 0, 0, 0, pageDim[0], pageDim[1], pageDim[2],
                            GL_RED_INTEGER, GL_UNSIGNED_INT, marked.data());
        // Without skipping the march samples every block of the box: the bounds are the box's
        // faces (the same pixels, and only those, run the shader: a fair peer).
        const double lattice[3] = {boxLo[0], boxLo[1], boxLo[2]};
        const SampledCells cells =
            on ? sampledCells(marked, pageDim, partSkipping)
               : sampledCells(std::vector<std::uint32_t>(marked.size(), 1u), pageDim, false);
        rayBounds->setFaces(cells.cells, cells.dim, lattice, cells.voxels * voxel);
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

    static gl::Texture volumeTexture(GLenum internal, int w, int h, int d, GLenum format,
                                     GLenum type, const void* data, GLenum filter) {
        gl::Texture t = gl::createTexture(GL_TEXTURE_3D);
        glTextureStorage3D(t.get(), 1, internal, w, h, d);
        glTextureSubImage3D(t.get(), 0, 0, 0, 0, w, h, d, format, type, data);
        glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, GLint(filter));
        glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, GLint(filter));
        for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
            glTextureParameteri(t.get(), wrap, GL_CLAMP_TO_EDGE);
        return t;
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
    mImpl->page =
        Impl::volumeTexture(GL_R32UI, 1, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_INT, &none, GL_NEAREST);
    mImpl->density = Impl::volumeTexture(GL_R32F, 1, 1, 1, GL_RED, GL_FLOAT, zero, GL_LINEAR);
    mImpl->gradient = Impl::volumeTexture(GL_RGB32F, 1, 1, 1, GL_RGB, GL_FLOAT, zero, GL_LINEAR);
    mImpl->aoPage =
        Impl::volumeTexture(GL_R32UI, 1, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_INT, &none, GL_NEAREST);
    mImpl->ao = Impl::volumeTexture(GL_R8, 1, 1, 1, GL_RED, GL_FLOAT, zero, GL_LINEAR);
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
    const auto t0 = Clock::now();
    Impl& m = *mImpl;
    BrickVolume built;
    const BrickVolume& v =
        bricksOf(step, built);  // the compact form as it is, or float bricks built now
    m.unit = v.unit;
    m.voxel = v.voxelSize;
    // A preview's coarser voxel: its samples are opaque as over the exact bake's voxels.
    m.opacityScale = v.opacityVoxel > 0 ? v.voxelSize / v.opacityVoxel : 1.0;
    for (int a = 0; a < 3; ++a) m.origin[a] = v.origin[std::size_t(a)];
    m.stats.bricks = v.bricks;
    m.stats.gpuBytes = 0;
    m.stats.transparentBricks = 0, m.stats.transparentParts = 0;
    m.pageHost = v.page;
    m.pagePacked.clear();
    const auto tParts = Clock::now();
    m.partRanges = brickPartRanges(v);
    m.stats.partRangesSeconds = std::chrono::duration<double>(Clock::now() - tParts).count();
    m.transparencyKey.clear();
    if (v.empty()) {
        m.boxLo[0] = m.boxLo[1] = m.boxLo[2] = 0;
        m.boxHi[0] = m.boxHi[1] = m.boxHi[2] = 0;
        m.pageDim = {0, 0, 0};
        m.hasGradient = false;
    } else {
        m.blockLo = v.blockLo, m.pageDim = v.pageDim, m.atlasSize = v.atlasSize();
        for (int a = 0; a < 3; ++a) {
            m.boxLo[a] = double(v.blockLo[std::size_t(a)]) * 8.0 * v.voxelSize;
            m.boxHi[a] =
                double(v.blockLo[std::size_t(a)] + v.pageDim[std::size_t(a)]) * 8.0 * v.voxelSize;
        }
        m.pagePacked = packedPage(v.page, v.slots);
        m.page =
            Impl::volumeTexture(GL_R32UI, v.pageDim[0], v.pageDim[1], v.pageDim[2], GL_RED_INTEGER,
                                GL_UNSIGNED_INT, m.pagePacked.data(), GL_NEAREST);
        const auto as = v.atlasSize();
        // The texels as they are: float, or UNORM codes that the shader scales by the unit.
        const bool f32 = v.format == cache::TexelFormat::F32,
                   u16 = v.format == cache::TexelFormat::U16;
        const GLenum internal = f32 ? GL_R32F : u16 ? GL_R16 : GL_R8;
        const GLenum type = f32 ? GL_FLOAT : u16 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_BYTE;
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        m.density =
            Impl::volumeTexture(internal, as[0], as[1], as[2], GL_RED, type, v.texels(), GL_LINEAR);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
        const std::size_t texels = v.texelCount();
        m.stats.gpuBytes = v.page.size() * 4 + texels * cache::texelBytes(v.format);
        m.hasGradient = !v.gradient.empty();
        if (m.hasGradient) {
            // Float32: |grad rho| in world units reaches 4e5 at 1e7 particles (rho 4545 over
            // h = 0.012), past half floats' 65504: RGBA16F turned those texels into Inf (black
            // specks in the shaded picture).
            m.gradient = Impl::volumeTexture(GL_RGB32F, as[0], as[1], as[2], GL_RGB, GL_FLOAT,
                                             v.gradient.data(), GL_LINEAR);
            m.stats.gpuBytes += texels * 12;
        }
    }
    m.hasAo = step.occlusion && !step.occlusion->empty();
    if (m.hasAo) {  // the AO grid through the same brick builder (A as its "density")
        const kernels::OcclusionGrid& g = *step.occlusion;
        cache::BakedStep a;
        a.blocks.origins = g.origins;
        a.blocks.density.resize(g.values.size());
        for (std::size_t i = 0; i < g.values.size(); ++i)
            a.blocks.density[i] = float(g.values[i]) / 255.0f;
        a.frame = g.frame;
        const BrickVolume av = buildBrickVolume(a);
        m.aoBlockLo = av.blockLo, m.aoPageDim = av.pageDim, m.aoAtlasSize = av.atlasSize();
        m.aoVoxel = g.frame.voxelSize;
        for (int k = 0; k < 3; ++k)
            m.aoShift[k] = g.frame.origin[std::size_t(k)] - step.frame.origin[std::size_t(k)];
        const std::vector<std::uint32_t> aoPage = packedPage(av.page, av.slots);
        m.aoPage = Impl::volumeTexture(GL_R32UI, av.pageDim[0], av.pageDim[1], av.pageDim[2],
                                       GL_RED_INTEGER, GL_UNSIGNED_INT, aoPage.data(), GL_NEAREST);
        const auto as = av.atlasSize();
        m.ao = Impl::volumeTexture(GL_R8, as[0], as[1], as[2], GL_RED, GL_FLOAT, av.density.data(),
                                   GL_LINEAR);
        m.stats.gpuBytes +=
            av.page.size() * 4 + std::size_t(as[0]) * std::size_t(as[1]) * std::size_t(as[2]);
    }
    gl::check("volume upload");
    glFinish();
    m.stats.uploadSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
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
    for (int a = 0; a < 3; ++a)
        lo[a] = mImpl->boxLo[a], hi[a] = mImpl->boxHi[a], origin[a] = mImpl->origin[a];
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
    const ViewSetup view =
        viewFor(scene, m.boxLo, m.boxHi, m.origin, double(width) / double(height));
    const bool ao = m.hasAo && scene.ambientOcclusion.enabled;
    m.program = &m.variant(scene.shading != Shading::None || scene.silhouettes, m.hasGradient, ao,
                           scene.preintegration, scene.silhouettes);
    const gl::Program& p = *m.program;
    p.setMatrix("uInvViewProj", view.invViewProj);
    p.setMatrix("uViewProj", view.viewProj);
    m.uniform("uFirstHitAlpha", 0.5f);
    m.uniform3("uEye", float(view.eye[0]), float(view.eye[1]), float(view.eye[2]));
    m.uniform("uPage", 0), m.uniform("uDensity", 1), m.uniform("uGradient", 2),
        m.uniform("uColourMap", 3);
    m.uniform3i("uBlockLo", m.blockLo), m.uniform3i("uPageDim", m.pageDim);
    m.uniform3("uAtlasSize", float(m.atlasSize[0]), float(m.atlasSize[1]), float(m.atlasSize[2]));
    m.uniform("uVoxel", float(m.voxel));
    m.uniform3("uBoxLo", float(m.boxLo[0]), float(m.boxLo[1]), float(m.boxLo[2]));
    m.uniform3("uBoxHi", float(m.boxHi[0]), float(m.boxHi[1]), float(m.boxHi[2]));
    const double ref = scene.densityReference.value_or(densityReference);
    const double invRef = ref > 0 && std::isfinite(ref) ? 1.0 / ref : 0.0;
    m.uniform("uInvReference", float(invRef * double(m.unit)));  // texel * unit / reference
    m.classify(scene, invRef);
    const double opacitySteps = scene.rayStep * m.opacityScale;
    // Each ray from its first sampled brick to its last (RayBounds.h; without skipping every
    // block of the box is sampled).
    m.stats.rayBounded = m.useRayBounds && !m.pageHost.empty() &&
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
    m.uniform3i("uAoBlockLo", m.aoBlockLo), m.uniform3i("uAoPageDim", m.aoPageDim);
    m.uniform3("uAoAtlasSize", float(m.aoAtlasSize[0]), float(m.aoAtlasSize[1]),
               float(m.aoAtlasSize[2]));
    m.uniform("uAoVoxel", float(m.aoVoxel));
    m.uniform3("uAoShift", float(m.aoShift[0]), float(m.aoShift[1]), float(m.aoShift[2]));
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
    glBindTextureUnit(0, m.page.get());
    glBindTextureUnit(1, m.density.get());
    glBindTextureUnit(2, m.gradient.get());
    glBindTextureUnit(3, m.colourMap.get());
    glBindTextureUnit(6, m.aoPage.get()), glBindTextureUnit(7, m.ao.get());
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
