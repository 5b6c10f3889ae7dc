// SPDX-License-Identifier: MIT
#include "plume/render/FrameRenderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "Gl.h"
#include "ShaderPrograms.h"
#include "plume/Error.h"
#include "plume/kernels/Occlusion.h"

namespace plume::render {

using Clock = std::chrono::steady_clock;

struct FrameRenderer::Impl {
    std::uint64_t revision = 0;
    VolumeRenderer volume;
    ParticleRenderer particles;
    GeometryTarget layer;
    gl::Program compose;
    gl::VertexArray vao;
    gl::RenderTarget target;
    bool hasVolume = false;
    double origin[3] = {0, 0, 0};
    std::vector<GeometryPass> passes;
    FrameStats stats;
    // The step's AO at each particle's centre (1 byte each), and the strength it was sent with.
    std::vector<std::uint8_t> particleAo;
    double aoSent = -1;
    bool colourIsVector = false;  // the legend says |v|: setColourIsVector

    /// compose.frag over the bound framebuffer: `composite` the layer over the background (set
    /// uBackground first), `edges` the depth silhouettes (threshold in world units).
    void drawCompose(GLuint colourTex, GLuint depthTex, bool composite, bool edges,
                     double threshold, double nearPlane, double farPlane,
                     const std::array<double, 3>& edgeColour) {
        compose.set("uColour", 0), compose.set("uDepth", 1);
        compose.set("uComposite", composite ? 1 : 0), compose.set("uEdges", edges ? 1 : 0);
        compose.set("uThreshold", float(threshold));
        compose.set("uNear", float(nearPlane)), compose.set("uFar", float(farPlane));
        compose.set("uEdgeColour", edgeColour);
        glUseProgram(compose.get());
        glBindTextureUnit(0, colourTex);  // unused without `composite`
        glBindTextureUnit(1, depthTex);
        glBindVertexArray(vao.get());
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glBindVertexArray(0);
        glBindTextureUnit(0, 0), glBindTextureUnit(1, 0);
        glUseProgram(0);
    }
    void ensureTarget(int w, int h) {
        if (!target.matches(w, h))
            target = gl::RenderTarget("frame target", w, h, {{GL_COLOR_ATTACHMENT0, GL_RGBA8}});
    }
};

FrameRenderer::FrameRenderer() : mImpl(std::make_unique<Impl>()) {
    mImpl->compose = gl::Program(shaders::program("compose"));
    GLuint vao = 0;
    glCreateVertexArrays(1, &vao);
    mImpl->vao = gl::VertexArray(vao);
    gl::check("frame renderer set-up");
}

FrameRenderer::~FrameRenderer() = default;

VolumeRenderer& FrameRenderer::volume() noexcept {
    return mImpl->volume;
}
ParticleRenderer& FrameRenderer::particles() noexcept {
    return mImpl->particles;
}
const FrameStats& FrameRenderer::stats() const noexcept {
    return mImpl->stats;
}
void FrameRenderer::setColourIsVector(bool vector) {
    mImpl->colourIsVector = vector;
    ++mImpl->revision;
}
void FrameRenderer::addGeometryPass(GeometryPass pass) {
    mImpl->passes.push_back(std::move(pass));
    ++mImpl->revision;
}
void FrameRenderer::setHighlight(std::span<const std::uint8_t> mask) {
    mImpl->particles.setHighlight(mask);
    ++mImpl->revision;
}
void FrameRenderer::setOcclusion(std::span<const std::uint8_t> occlusion) {
    mImpl->particles.setOcclusion(occlusion);
    ++mImpl->revision;
}
std::uint64_t FrameRenderer::revision() const noexcept {
    return mImpl->revision;
}

void FrameRenderer::upload(const cache::BakedStep& step) {
    take(step, false);
}

void FrameRenderer::show(const cache::BakedStep& step) {
    take(step, true);
}

void FrameRenderer::take(const cache::BakedStep& step, bool resident) {
    Impl& m = *mImpl;
    ++m.revision;
    const auto t0 = Clock::now();
    // Every step replaces the volume drawn, even without a density: in the particle modes none
    // is baked, and the previous volume must not linger behind the particles.
    if (resident)
        m.volume.show(step);
    else
        m.volume.upload(step);
    m.hasVolume = step.hasVolume();
    for (int a = 0; a < 3; ++a) m.origin[a] = step.frame.origin[std::size_t(a)];
    if (step.particles)
        m.particles.upload(*step.particles);
    else
        m.particles.upload(cache::ParticleSet{});
    m.particleAo.clear(), m.aoSent = -1;
    if (step.particles && step.occlusion) {  // AO on: sample it once per particle (uint8)
        m.particleAo.resize(step.particles->count);
        kernels::occlusionAtPoints(*step.occlusion, step.frame.origin, step.particles->xyz,
                                   m.particleAo);
    }
    m.stats.uploadSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    m.stats.gpuBytes = m.volume.stats().gpuBytes + m.particles.stats().gpuBytes;
}

void FrameRenderer::bounds(const Scene& scene, double lo[3], double hi[3], double origin[3]) const {
    const Impl& m = *mImpl;
    double vo[3];
    m.volume.bounds(lo, hi, vo);
    for (int a = 0; a < 3; ++a) origin[a] = m.origin[a];
    // Volume mode frames the volume's box, exactly as the raycaster does (the geometry layer
    // must see its camera); the particle modes frame the particles.
    if (scene.mode == RenderMode::Volume && m.hasVolume) return;
    double plo[3], phi[3];
    if (m.particles.bounds(scene, plo, phi))
        for (int a = 0; a < 3; ++a) lo[a] = plo[a], hi[a] = phi[a];
}

ViewSetup FrameRenderer::view(const Scene& scene, double aspect) const {
    double lo[3], hi[3], origin[3];
    bounds(scene, lo, hi, origin);
    return viewFor(scene, lo, hi, origin, aspect);
}

void FrameRenderer::draw(const Scene& scene, int width, int height, double densityReference) {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
        throw plume::Error("image size " + std::to_string(width) + "x" + std::to_string(height) +
                           " is out of range");
    Impl& m = *mImpl;
    const auto t0 = Clock::now();
    m.ensureTarget(width, height);
    // The spheres' AO at the scene's strength (0 or AO off: none), re-sent only when it changes.
    const double aoWanted = scene.ambientOcclusion.enabled && !m.particleAo.empty()
                                ? scene.ambientOcclusion.strength
                                : 0.0;
    if (aoWanted != m.aoSent && (!m.particleAo.empty() || m.aoSent > 0)) {
        std::vector<std::uint8_t> scaled;
        if (aoWanted > 0)
            for (const std::uint8_t a : m.particleAo)
                scaled.push_back(std::uint8_t(std::lround(a * aoWanted)));
        m.particles.setOcclusion(scaled);
        m.aoSent = aoWanted;
    }
    const ViewSetup view = this->view(scene, double(width) / double(height));
    double lo[3], hi[3], origin[3];
    bounds(scene, lo, hi, origin);
    const double sceneRadius = std::max(
        0.5 * std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                        (hi[2] - lo[2]) * (hi[2] - lo[2])),
        1e-30);

    // 1. Geometry into the layer.
    m.layer.begin(width, height);
    if (scene.mode == RenderMode::Volume)
        m.particles.draw(scene, view, width, height, true);  // markers only
    else
        m.particles.draw(scene, view, width, height);
    for (const GeometryPass& pass : m.passes) pass(scene, view, width, height);
    m.layer.end();
    m.stats.geometrySeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const GeometryLayer layer = m.layer.layer();

    const gl::BindScope bound(m.target);  // the caller's framebuffer and viewport again at the end
    const bool volumeMode = scene.mode == RenderMode::Volume;
    // 2. Volume mode: the raycaster stops at the layer and blends it; its picture is the base.
    if (volumeMode) {
        m.volume.draw(scene, width, height, densityReference, &layer);  // restores our binding
        m.volume.blitToCurrent(0, 0, width, height);
    }
    // 3. Composition: layer over background (particle modes) and the depth silhouettes.
    const bool edges = scene.depthSilhouettes.enabled;
    if (!volumeMode || edges) {
        m.compose.set("uBackground", scene.background);
        // Volume mode: the silhouettes run over the volume's first-hit depth (geometry included).
        m.drawCompose(layer.colourTexture,
                      volumeMode ? m.volume.firstHitTexture() : layer.depthTexture, !volumeMode,
                      edges, scene.depthSilhouettes.threshold * sceneRadius, view.nearPlane,
                      view.farPlane, {0, 0, 0});
    }
    gl::check("frame composition");
    m.stats.frameSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
}

Image FrameRenderer::render(const Scene& scene, int width, int height, double densityReference) {
    const auto t0 = Clock::now();
    draw(scene, width, height, densityReference);
    Impl& m = *mImpl;
    Image img{width, height,
              std::vector<std::uint8_t>(std::size_t(width) * std::size_t(height) * 4)};
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(m.target.texture(0), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(img.rgba.size()),
                      img.rgba.data());
    gl::check("frame read-back");
    flipRows(img);  // GL rows bottom to top; images top to bottom
    if (scene.mode != RenderMode::Volume && scene.particles.legend && m.particles.hasColour()) {
        const auto r = m.particles.colourRange(scene);
        const std::string& map =
            scene.particles.colourMap.empty() ? scene.colourMap : scene.particles.colourMap;
        const std::string& a = scene.particles.colourAttribute;
        const std::string label =
            (mImpl->colourIsVector ? "|" + a + "|" : a) + "  " + colourRangeNote(scene.particles);
        drawLegend(img, colourMap(map), label, r[0], r[1]);
    }
    m.stats.frameSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return img;
}

void FrameRenderer::blitToCurrent(int x, int y, int width, int height) {
    Impl& m = *mImpl;
    GLint target = 0;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
    glBlitNamedFramebuffer(m.target.framebuffer(), GLuint(target), 0, 0, m.target.width(),
                           m.target.height(), x, y, x + width, y + height, GL_COLOR_BUFFER_BIT,
                           GL_LINEAR);
    gl::check("frame blit");
}

std::vector<std::uint8_t> FrameRenderer::depthEdgesOnGpu(const std::vector<float>& windowDepth,
                                                         int w, int h, double nearPlane,
                                                         double farPlane, double threshold) {
    if (w <= 0 || h <= 0 || windowDepth.size() != std::size_t(w) * std::size_t(h))
        throw plume::Error("depthEdgesOnGpu: the depth image does not hold w x h values");
    Impl& m = *mImpl;
    gl::Texture depth = gl::createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(depth.get(), 1, GL_DEPTH_COMPONENT32F, w, h);
    glTextureSubImage2D(depth.get(), 0, 0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT,
                        windowDepth.data());
    glTextureParameteri(depth.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(depth.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    const gl::RenderTarget edgesTarget("depth edges target", w, h,
                                       {{GL_COLOR_ATTACHMENT0, GL_RGBA8}});
    const GLuint colour = edgesTarget.texture(0);
    const float clear[4] = {0, 0, 0, 0};
    glClearNamedFramebufferfv(edgesTarget.framebuffer(), GL_COLOR, 0, clear);
    {
        const gl::BindScope bound(edgesTarget);
        m.drawCompose(colour, depth.get(), false, true, threshold, nearPlane, farPlane, {1, 1, 1});
    }
    std::vector<std::uint8_t> rgba(std::size_t(w) * std::size_t(h) * 4),
        edges(std::size_t(w) * std::size_t(h));
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(colour, 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(rgba.size()), rgba.data());
    gl::check("depth edges");
    for (std::size_t i = 0; i < edges.size(); ++i) edges[i] = rgba[4 * i] > 127 ? 1 : 0;
    return edges;
}

}  // namespace plume::render
