// SPDX-License-Identifier: MIT
#include "plume/render/ParticleRenderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

#include "ColourMapTexture.h"
#include "Gl.h"
#include "ShaderPrograms.h"
#include "SpriteSize.h"
#include "plume/Error.h"

namespace plume::render {

namespace {

gl::Buffer storage(const void* data, std::size_t bytes) {
    GLuint b = 0;
    glCreateBuffers(1, &b);
    glNamedBufferStorage(b, GLsizeiptr(std::max<std::size_t>(bytes, 16)), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
    if (data && bytes) glNamedBufferSubData(b, 0, GLsizeiptr(bytes), data);
    return gl::Buffer(b);
}

constexpr std::array<double, 3> kHighlightColour{1.0, 0.2, 0.8};
constexpr float kHighlightScale = 2.0f;  // spheres and points
constexpr float kMarkerScale = 4.0f;     // markers inside the volume: seen through the density

}  // namespace

struct ParticleRenderer::Impl {
    gl::Program spheres, sprites, points;
    gl::VertexArray vao,
        attributes;  // empty (storage-buffer quads), vertex attributes (sprites, points)
    float maxPointSize = 1;
    bool quadsLastDraw = false, forceQuads = false;
    gl::Buffer dummy, positions, colours, radii, axes, mask, selected, occlusion;
    gl::Texture colourMap;
    std::string colourMapName;
    std::size_t count = 0, selectedCount = 0;
    bool hasColour = false, hasRadius = false, hasAxes = false, hasOcclusion = false;
    std::array<float, 2> range{0, 0};
    std::array<float, 2> percentiles{0, 0};  // the 1st and 99th of the finite colour values
    std::array<float, 3> lo{0, 0, 0}, hi{0, 0, 0};
    float spacing = 0, maxRadius = 0;
    ParticleStats stats;

    void bindAttributes();
};

ParticleRenderer::ParticleRenderer() : mImpl(std::make_unique<Impl>()) {
    if (epoxy_gl_version() < 45) throw plume::Error("the particle renderer needs OpenGL 4.5 core");
    Impl& m = *mImpl;
    m.spheres = gl::Program(shaders::program("spheres"));
    m.sprites = gl::Program(shaders::program("sprites"));
    m.points = gl::Program(shaders::program("points"));
    GLuint vao = 0;
    glCreateVertexArrays(1, &vao);
    m.vao = gl::VertexArray(vao);
    glCreateVertexArrays(1, &vao);
    m.attributes = gl::VertexArray(vao);
    GLfloat range[2] = {1, 1};
    glGetFloatv(GL_POINT_SIZE_RANGE, range);
    m.maxPointSize = std::max(range[1], 1.0f);
    m.dummy = storage(nullptr, 16);  // bound wherever a set has no such attribute
    gl::check("particle renderer set-up");
}

ParticleRenderer::~ParticleRenderer() = default;

namespace {

/// Attribute `loc` from `buffer` (binding = loc), or disabled (the shader then reads 0).
void attribute(GLuint vao, GLuint loc, const gl::Buffer& buffer, GLint size, GLenum type,
               bool normalised, GLuint stride, GLuint offset = 0, GLuint binding = ~0u) {
    if (binding == ~0u) binding = loc;
    if (!buffer) {
        glDisableVertexArrayAttrib(vao, loc);
        return;
    }
    glEnableVertexArrayAttrib(vao, loc);
    glVertexArrayAttribFormat(vao, loc, size, type, normalised ? GL_TRUE : GL_FALSE, offset);
    glVertexArrayAttribBinding(vao, loc, binding);
    glVertexArrayVertexBuffer(vao, binding, buffer.get(), 0, GLsizei(stride));
}

}  // namespace

void ParticleRenderer::Impl::bindAttributes() {
    const GLuint a = attributes.get();
    attribute(a, 0, positions, 3, GL_FLOAT, false, 12);
    attribute(a, 1, colours, 1, GL_FLOAT, false, 4);
    attribute(a, 2, radii, 1, GL_FLOAT, false, 4);
    attribute(a, 3, axes, 3, GL_FLOAT, false, 36, 0, 3);
    attribute(a, 4, axes, 3, GL_FLOAT, false, 36, 12, 3);
    attribute(a, 5, axes, 3, GL_FLOAT, false, 36, 24, 3);
    attribute(a, 6, mask, 1, GL_UNSIGNED_BYTE, true, 1);
    attribute(a, 7, occlusion, 1, GL_UNSIGNED_BYTE, true, 1);
    glVertexArrayElementBuffer(a, selected ? selected.get() : 0);
}

std::array<float, 2> colourPercentiles(const std::vector<float>& values,
                                       std::array<float, 2> minMax) {
    // An even stride through at most 2^16 finite values: the 1st and 99th percentiles move by
    // well under a percent of the range from the exact ones.
    std::vector<float> sample;
    const std::size_t stride = std::max<std::size_t>(1, values.size() >> 16);
    for (std::size_t i = 0; i < values.size(); i += stride)
        if (std::isfinite(values[i])) sample.push_back(values[i]);
    if (sample.size() < 2) return minMax;
    auto at = [&](double q) {
        const std::size_t k =
            std::min(sample.size() - 1, std::size_t(q * double(sample.size() - 1) + 0.5));
        std::nth_element(sample.begin(), sample.begin() + std::ptrdiff_t(k), sample.end());
        return sample[k];
    };
    const float lo = at(0.01), hi = at(0.99);
    return lo < hi ? std::array<float, 2>{lo, hi} : minMax;  // a constant bulk: the full range
}

void ParticleRenderer::upload(const cache::ParticleSet& set) {
    const auto t0 = std::chrono::steady_clock::now();
    Impl& m = *mImpl;
    m.count = set.count;
    m.positions = storage(set.xyz.data(), set.xyz.size() * sizeof(float));
    m.hasColour = !set.colour.empty();
    m.colours =
        m.hasColour ? storage(set.colour.data(), set.colour.size() * sizeof(float)) : gl::Buffer();
    m.hasRadius = !set.radius.empty();
    m.radii =
        m.hasRadius ? storage(set.radius.data(), set.radius.size() * sizeof(float)) : gl::Buffer();
    m.hasAxes = !set.axes.empty();
    m.axes = m.hasAxes ? storage(set.axes.data(), set.axes.size() * sizeof(float)) : gl::Buffer();
    m.mask = {}, m.selected = {}, m.occlusion = {};
    m.selectedCount = 0, m.hasOcclusion = false;
    m.range = set.colourRange;
    m.percentiles = colourPercentiles(set.colour, set.colourRange);
    m.lo = set.lo, m.hi = set.hi;
    m.spacing = set.spacing;
    m.maxRadius = 0;
    for (float r : set.radius) m.maxRadius = std::max(m.maxRadius, r);
    m.stats = {};
    m.stats.particles = set.count;
    m.stats.gpuBytes =
        (set.xyz.size() + set.colour.size() + set.radius.size() + set.axes.size()) * sizeof(float);
    m.bindAttributes();
    gl::check("particle upload");
    glFinish();
    m.stats.uploadSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void ParticleRenderer::setHighlight(std::span<const std::uint8_t> mask) {
    Impl& m = *mImpl;
    if (!mask.empty() && mask.size() != m.count)
        throw plume::Error("highlight mask of " + std::to_string(mask.size()) + " values for " +
                           std::to_string(m.count) + " particles");
    std::vector<std::uint32_t> bits((mask.size() + 3) / 4, 0), indices;
    for (std::size_t i = 0; i < mask.size(); ++i)
        if (mask[i]) bits[i / 4] |= 0xffu << (8 * (i % 4)), indices.push_back(std::uint32_t(i));
    m.selectedCount = indices.size();
    m.mask = indices.empty() ? gl::Buffer() : storage(bits.data(), bits.size() * 4);
    m.selected = indices.empty() ? gl::Buffer() : storage(indices.data(), indices.size() * 4);
    m.stats.highlighted = indices.size();
    m.bindAttributes();
    gl::check("highlight upload");
}

void ParticleRenderer::setOcclusion(std::span<const std::uint8_t> occlusion) {
    Impl& m = *mImpl;
    if (!occlusion.empty() && occlusion.size() != m.count)
        throw plume::Error("occlusion of " + std::to_string(occlusion.size()) + " values for " +
                           std::to_string(m.count) + " particles");
    m.hasOcclusion = !occlusion.empty();
    std::vector<std::uint8_t> padded(occlusion.begin(), occlusion.end());
    padded.resize((padded.size() + 3) / 4 * 4, 0);  // whole uints for the shader
    m.occlusion = m.hasOcclusion ? storage(padded.data(), padded.size()) : gl::Buffer();
    m.bindAttributes();
}

double ParticleRenderer::radius(const Scene& scene) const noexcept {
    if (scene.particles.radius > 0) return scene.particles.radius;
    // Half the mean spacing (V / N)^(1/3) = (4 pi / 3)^(1/3) r0: neighbours on a lattice touch.
    return mImpl->spacing > 0 ? 0.5 * 1.6119919540164696 * double(mImpl->spacing) : 1e-3;
}

std::array<double, 2> ParticleRenderer::colourRange(const Scene& scene) const noexcept {
    if (scene.particles.colourRange) return *scene.particles.colourRange;
    const std::array<float, 2> r =
        scene.particles.autoRange == AutoRange::Percentiles ? mImpl->percentiles : mImpl->range;
    return {double(r[0]), double(r[1])};
}

bool ParticleRenderer::bounds(const Scene& scene, double lo[3], double hi[3]) const noexcept {
    const Impl& m = *mImpl;
    if (m.count == 0) return false;
    double pad = std::max(radius(scene), double(m.maxRadius));
    if (m.hasAxes) pad *= 4.0;  // the longest semi-axis is at most 4 radii
    for (int a = 0; a < 3; ++a)
        lo[a] = double(m.lo[std::size_t(a)]) - pad, hi[a] = double(m.hi[std::size_t(a)]) + pad;
    return true;
}

std::size_t ParticleRenderer::count() const noexcept {
    return mImpl->count;
}
bool ParticleRenderer::hasColour() const noexcept {
    return mImpl->hasColour;
}
const ParticleStats& ParticleRenderer::stats() const noexcept {
    return mImpl->stats;
}

void ParticleRenderer::draw(const Scene& scene, const ViewSetup& view, int width, int height,
                            bool highlightsOnly) {
    Impl& m = *mImpl;
    if (m.count == 0 || (highlightsOnly && m.selectedCount == 0)) return;
    const ParticleStyle& style = scene.particles;
    updateColourMapTexture(m.colourMap, m.colourMapName,
                           style.colourMap.empty() ? scene.colourMap : style.colourMap);
    const std::array<double, 2> range = colourRange(scene);
    const bool asPoints = scene.mode == RenderMode::Points && !highlightsOnly;
    const float highlightScale = highlightsOnly ? kMarkerScale : kHighlightScale;
    // Pixels per unit of length / view depth, for the sprites' size.
    const float pixelScale =
        float(0.5 * double(height) / std::tan(0.5 * scene.camera.fovDeg * M_PI / 180.0));
    // Sprites when every glyph fits in a point: the largest glyph at the nearest corner of the
    // padded bounds. Else the quads draw those that do not fit: spriteSize() is the rule both
    // shaders include (shaders/sprite_size.glsl), here at the largest glyph's nearest depth and
    // the widest angle off the view axis, where it is largest.
    bool quads = false;
    if (!asPoints) {
        double lo[3], hi[3];
        bounds(scene, lo, hi);
        double big = std::max(radius(scene), double(m.maxRadius)) * (m.hasAxes ? 4.0 : 1.0) *
                     (m.selectedCount ? highlightScale : 1.0);
        double zmin = 1e300;
        for (int c = 0; c < 8; ++c) {
            const double p[3] = {c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1],
                                 c & 4 ? hi[2] : lo[2]};
            zmin = std::min(zmin, -(double(view.view[2]) * p[0] + double(view.view[6]) * p[1] +
                                    double(view.view[10]) * p[2] + double(view.view[14])));
        }
        // The widest angle off the view axis inside the picture bounds cos^2 from below.
        const double tanY = std::tan(0.5 * scene.camera.fovDeg * M_PI / 180.0),
                     tanX = tanY * double(width) / double(height);
        const double cos2 = 1.0 / (1.0 + tanX * tanX + tanY * tanY);
        quads = m.forceQuads || !(zmin - big > 0) ||
                spriteSize(float(big), float(zmin), float(zmin / std::sqrt(cos2)), pixelScale) >
                    m.maxPointSize;
    }
    // The eye ray through window point (x, y) is (far-plane point) - eye, affine in x and y:
    // the origin at window (0, 0) and the steps per pixel, in double from invViewProj.
    double ray[3][3];
    {
        auto farPoint = [&](double wx, double wy, double out[3]) {
            const double ndc[4] = {wx / width * 2 - 1, wy / height * 2 - 1, 1, 1};
            double r[4] = {0, 0, 0, 0};
            for (int row = 0; row < 4; ++row)
                for (int col = 0; col < 4; ++col)
                    r[row] += double(view.invViewProj[4 * col + row]) * ndc[col];
            for (int a = 0; a < 3; ++a) out[a] = r[a] / r[3] - view.eye[a];
        };
        double o[3], x1[3], y1[3];
        farPoint(0, 0, o), farPoint(1, 0, x1), farPoint(0, 1, y1);
        for (int a = 0; a < 3; ++a)
            ray[0][a] = o[a], ray[1][a] = x1[a] - o[a], ray[2][a] = y1[a] - o[a];
    }
    // What every particle program reads (ShaderPrograms.cpp declares them in the same groups).
    auto colourUniforms = [&](const gl::Program& p) {
        p.setMatrix("uViewProj", view.viewProj);
        p.set("uHasColour", m.hasColour ? 1 : 0);
        p.set("uColourRange", float(range[0]), float(range[1]));
        p.set("uUniformColour", style.colour);
        p.set("uHighlightColour", kHighlightColour);
        p.set("uHighlightScale", highlightScale);
        p.set("uColourMap", 0);
    };
    // What the glyphs (sprites and quads, spheres.frag) read besides.
    auto glyphUniforms = [&](const gl::Program& p, bool sprites) {
        colourUniforms(p);
        p.set("uEye", float(view.eye[0]), float(view.eye[1]), float(view.eye[2]));
        p.set("uRadius", float(radius(scene)));
        p.set("uHasRadius", m.hasRadius && !highlightsOnly ? 1 : 0);
        p.set("uHasAxes", m.hasAxes && !highlightsOnly ? 1 : 0);
        p.set("uHasOcclusion", m.hasOcclusion ? 1 : 0);
        p.set("uShading", int(style.shading));
        p.set("uPixelScale", pixelScale);
        p.set("uSprites", sprites ? 1 : 0);
        p.set("uRayOrigin", float(ray[0][0]), float(ray[0][1]), float(ray[0][2]));
        p.set("uRayDx", float(ray[1][0]), float(ray[1][1]), float(ray[1][2]));
        p.set("uRayDy", float(ray[2][0]), float(ray[2][1]), float(ray[2][2]));
        const auto& l = scene.lightDirection;
        const double ll = std::max(std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]), 1e-30);
        p.set("uLight", float(l[0] / ll), float(l[1] / ll), float(l[2] / ll));
    };
    glBindTextureUnit(0, m.colourMap.get());
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glEnable(GL_PROGRAM_POINT_SIZE);
    // Points and sprites: vertex attributes, highlights through the index list.
    const gl::Program& p = asPoints ? m.points : m.sprites;
    if (asPoints) {
        colourUniforms(p);
        p.set("uPointSize", float(style.pointSize));
    } else {
        glyphUniforms(p, true);
        p.set("uMaxPointSize", m.maxPointSize);
    }
    glUseProgram(p.get());
    glBindVertexArray(m.attributes.get());
    for (int pass = highlightsOnly ? 1 : 0; pass < 2 && !(m.forceQuads && !asPoints); ++pass) {
        if (pass == 1 && m.selectedCount == 0) break;
        p.set("uHighlightPass", pass);
        if (pass == 0)
            glDrawArrays(GL_POINTS, 0, GLsizei(m.count));
        else
            glDrawElements(GL_POINTS, GLsizei(m.selectedCount), GL_UNSIGNED_INT, nullptr);
    }
    glDisable(GL_PROGRAM_POINT_SIZE);
    if (quads) {  // glyphs too large for a sprite: instanced quads from the storage buffers
        const gl::Program& q = m.spheres;
        glyphUniforms(q, false);
        q.set("uHasMask", m.selectedCount ? 1 : 0);
        q.set("uSpriteLimit", m.forceQuads ? 0.0f : m.maxPointSize);
        auto bind = [&](GLuint index, const gl::Buffer& b) {
            glBindBufferBase(GL_SHADER_STORAGE_BUFFER, index, b ? b.get() : m.dummy.get());
        };
        bind(0, m.positions), bind(1, m.colours), bind(2, m.radii), bind(3, m.axes);
        bind(4, m.mask), bind(5, m.selected), bind(6, m.occlusion);
        glUseProgram(q.get());
        glBindVertexArray(m.vao.get());
        for (int pass = highlightsOnly ? 1 : 0; pass < 2; ++pass) {
            if (pass == 1 && m.selectedCount == 0) break;
            q.set("uHighlightPass", pass);
            glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4,
                                  GLsizei(pass ? m.selectedCount : m.count));
        }
        for (GLuint i = 0; i < 7; ++i) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, i, 0);
    }
    m.quadsLastDraw = quads;
    glBindVertexArray(0);
    glUseProgram(0);
    glDisable(GL_DEPTH_TEST);
    gl::check("particle draw");
}

bool ParticleRenderer::usedQuads() const noexcept {
    return mImpl->quadsLastDraw;
}
void ParticleRenderer::setForceQuads(bool quads) noexcept {
    mImpl->forceQuads = quads;
}

}  // namespace plume::render
