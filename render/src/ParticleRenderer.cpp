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
#include "Shaders.h"
#include "plume/Error.h"

namespace plume::render {

namespace {

/// A program and its uniform locations, looked up once.
struct Program {
    gl::Program program;
    std::unordered_map<std::string, GLint> locations;
    GLint loc(const char* name) {
        auto it = locations.find(name);
        if (it == locations.end()) it = locations.emplace(name, glGetUniformLocation(program.get(), name)).first;
        return it->second;
    }
    void set(const char* n, int v) { glProgramUniform1i(program.get(), loc(n), v); }
    void set(const char* n, float v) { glProgramUniform1f(program.get(), loc(n), v); }
    void set(const char* n, float x, float y) { glProgramUniform2f(program.get(), loc(n), x, y); }
    void set(const char* n, float x, float y, float z) { glProgramUniform3f(program.get(), loc(n), x, y, z); }
    void set3(const char* n, const std::array<double, 3>& v) { set(n, float(v[0]), float(v[1]), float(v[2])); }
    void matrix(const char* n, const float* m) { glProgramUniformMatrix4fv(program.get(), loc(n), 1, GL_FALSE, m); }
};

gl::Buffer storage(const void* data, std::size_t bytes) {
    GLuint b = 0;
    glCreateBuffers(1, &b);
    glNamedBufferStorage(b, GLsizeiptr(std::max<std::size_t>(bytes, 16)), nullptr, GL_DYNAMIC_STORAGE_BIT);
    if (data && bytes) glNamedBufferSubData(b, 0, GLsizeiptr(bytes), data);
    return gl::Buffer(b);
}

constexpr std::array<double, 3> kHighlightColour{1.0, 0.2, 0.8};
constexpr float kHighlightScale = 2.0f;        // spheres and points
constexpr float kMarkerScale = 4.0f;           // markers inside the volume: seen through the density

}  // namespace

struct ParticleRenderer::Impl {
    Program spheres, points;
    gl::VertexArray vao;
    gl::Buffer dummy, positions, colours, radii, axes, mask, selected, occlusion;
    gl::Texture colourMap;
    std::string colourMapName;
    std::size_t count = 0, selectedCount = 0;
    bool hasColour = false, hasRadius = false, hasAxes = false, hasOcclusion = false;
    std::array<float, 2> range{0, 0};
    std::array<float, 3> lo{0, 0, 0}, hi{0, 0, 0};
    float spacing = 0, maxRadius = 0;
    ParticleStats stats;
};

ParticleRenderer::ParticleRenderer() : mImpl(std::make_unique<Impl>()) {
    if (epoxy_gl_version() < 45) throw plume::Error("the particle renderer needs OpenGL 4.5 core");
    Impl& m = *mImpl;
    m.spheres.program = gl::linkProgram(shaders::spheresVert, shaders::spheresFrag, "spheres");
    m.points.program = gl::linkProgram(shaders::pointsVert, shaders::pointsFrag, "points");
    GLuint vao = 0;
    glCreateVertexArrays(1, &vao);
    m.vao = gl::VertexArray(vao);
    m.dummy = storage(nullptr, 16);  // bound wherever a set has no such attribute
    gl::check("particle renderer set-up");
}

ParticleRenderer::~ParticleRenderer() = default;

void ParticleRenderer::upload(const cache::ParticleSet& set) {
    const auto t0 = std::chrono::steady_clock::now();
    Impl& m = *mImpl;
    m.count = set.count;
    m.positions = storage(set.xyz.data(), set.xyz.size() * sizeof(float));
    m.hasColour = !set.colour.empty();
    m.colours = m.hasColour ? storage(set.colour.data(), set.colour.size() * sizeof(float)) : gl::Buffer();
    m.hasRadius = !set.radius.empty();
    m.radii = m.hasRadius ? storage(set.radius.data(), set.radius.size() * sizeof(float)) : gl::Buffer();
    m.hasAxes = !set.axes.empty();
    m.axes = m.hasAxes ? storage(set.axes.data(), set.axes.size() * sizeof(float)) : gl::Buffer();
    m.mask = {}, m.selected = {}, m.occlusion = {};
    m.selectedCount = 0, m.hasOcclusion = false;
    m.range = set.colourRange;
    m.lo = set.lo, m.hi = set.hi;
    m.spacing = set.spacing;
    m.maxRadius = 0;
    for (float r : set.radius) m.maxRadius = std::max(m.maxRadius, r);
    m.stats = {};
    m.stats.particles = set.count;
    m.stats.gpuBytes = (set.xyz.size() + set.colour.size() + set.radius.size() + set.axes.size()) * sizeof(float);
    gl::check("particle upload");
    glFinish();
    m.stats.uploadSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void ParticleRenderer::setHighlight(std::span<const std::uint8_t> mask) {
    Impl& m = *mImpl;
    if (!mask.empty() && mask.size() != m.count)
        throw plume::Error("highlight mask of " + std::to_string(mask.size()) + " values for " + std::to_string(m.count) +
                           " particles");
    std::vector<std::uint32_t> bits((mask.size() + 3) / 4, 0), indices;
    for (std::size_t i = 0; i < mask.size(); ++i)
        if (mask[i]) bits[i / 4] |= 0xffu << (8 * (i % 4)), indices.push_back(std::uint32_t(i));
    m.selectedCount = indices.size();
    m.mask = indices.empty() ? gl::Buffer() : storage(bits.data(), bits.size() * 4);
    m.selected = indices.empty() ? gl::Buffer() : storage(indices.data(), indices.size() * 4);
    m.stats.highlighted = indices.size();
    gl::check("highlight upload");
}

void ParticleRenderer::setOcclusion(std::span<const std::uint8_t> occlusion) {
    Impl& m = *mImpl;
    if (!occlusion.empty() && occlusion.size() != m.count)
        throw plume::Error("occlusion of " + std::to_string(occlusion.size()) + " values for " + std::to_string(m.count) +
                           " particles");
    m.hasOcclusion = !occlusion.empty();
    std::vector<std::uint8_t> padded(occlusion.begin(), occlusion.end());
    padded.resize((padded.size() + 3) / 4 * 4, 0);  // whole uints for the shader
    m.occlusion = m.hasOcclusion ? storage(padded.data(), padded.size()) : gl::Buffer();
}

double ParticleRenderer::radius(const Scene& scene) const noexcept {
    if (scene.particles.radius > 0) return scene.particles.radius;
    // Half the mean spacing (V / N)^(1/3) = (4 pi / 3)^(1/3) r0: neighbours on a lattice touch.
    return mImpl->spacing > 0 ? 0.5 * 1.6119919540164696 * double(mImpl->spacing) : 1e-3;
}

std::array<double, 2> ParticleRenderer::colourRange(const Scene& scene) const noexcept {
    if (scene.particles.colourRange) return *scene.particles.colourRange;
    return {double(mImpl->range[0]), double(mImpl->range[1])};
}

bool ParticleRenderer::bounds(const Scene& scene, double lo[3], double hi[3]) const noexcept {
    const Impl& m = *mImpl;
    if (m.count == 0) return false;
    double pad = std::max(radius(scene), double(m.maxRadius));
    if (m.hasAxes) pad *= 4.0;  // the longest semi-axis is at most 4 radii
    for (int a = 0; a < 3; ++a) lo[a] = double(m.lo[std::size_t(a)]) - pad, hi[a] = double(m.hi[std::size_t(a)]) + pad;
    return true;
}

std::size_t ParticleRenderer::count() const noexcept { return mImpl->count; }
bool ParticleRenderer::hasColour() const noexcept { return mImpl->hasColour; }
const ParticleStats& ParticleRenderer::stats() const noexcept { return mImpl->stats; }

void ParticleRenderer::draw(const Scene& scene, const ViewSetup& view, int width, int height, bool highlightsOnly) {
    Impl& m = *mImpl;
    if (m.count == 0 || (highlightsOnly && m.selectedCount == 0)) return;
    (void)width, (void)height;
    const ParticleStyle& style = scene.particles;
    updateColourMapTexture(m.colourMap, m.colourMapName, style.colourMap.empty() ? scene.colourMap : style.colourMap);
    const std::array<double, 2> range = colourRange(scene);
    const bool asPoints = scene.mode == RenderMode::Points && !highlightsOnly;
    Program& p = asPoints ? m.points : m.spheres;
    p.matrix("uViewProj", view.viewProj);
    p.set("uHasColour", m.hasColour ? 1 : 0);
    p.set("uHasMask", m.selectedCount ? 1 : 0);
    p.set("uColourRange", float(range[0]), float(range[1]));
    p.set3("uUniformColour", style.colour);
    p.set3("uHighlightColour", kHighlightColour);
    p.set("uHighlightScale", highlightsOnly ? kMarkerScale : kHighlightScale);
    p.set("uColourMap", 0);
    if (asPoints) {
        p.set("uPointSize", float(style.pointSize));
    } else {
        p.set("uEye", float(view.eye[0]), float(view.eye[1]), float(view.eye[2]));
        p.set("uRadius", float(radius(scene)));
        p.set("uHasRadius", m.hasRadius && !highlightsOnly ? 1 : 0);
        p.set("uHasAxes", m.hasAxes && !highlightsOnly ? 1 : 0);
        p.set("uHasOcclusion", m.hasOcclusion ? 1 : 0);
        p.set("uShading", int(style.shading));
        const auto& l = scene.lightDirection;
        const double ll = std::max(std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]), 1e-30);
        p.set("uLight", float(l[0] / ll), float(l[1] / ll), float(l[2] / ll));
    }
    auto bind = [&](GLuint index, const gl::Buffer& b) { glBindBufferBase(GL_SHADER_STORAGE_BUFFER, index, b ? b.get() : m.dummy.get()); };
    bind(0, m.positions), bind(1, m.colours), bind(2, m.radii), bind(3, m.axes);
    bind(4, m.mask), bind(5, m.selected), bind(6, m.occlusion);
    glBindTextureUnit(0, m.colourMap.get());
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glUseProgram(p.program.get());
    glBindVertexArray(m.vao.get());
    for (int pass = highlightsOnly ? 1 : 0; pass < 2; ++pass) {
        if (pass == 1 && m.selectedCount == 0) break;
        p.set("uHighlightPass", pass);
        const GLsizei n = GLsizei(pass ? m.selectedCount : m.count);
        if (asPoints) {
            glEnable(GL_PROGRAM_POINT_SIZE);
            glDrawArrays(GL_POINTS, 0, n);
            glDisable(GL_PROGRAM_POINT_SIZE);
        } else {
            glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, n);
        }
    }
    glBindVertexArray(0);
    glUseProgram(0);
    glDisable(GL_DEPTH_TEST);
    for (GLuint i = 0; i < 7; ++i) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, i, 0);
    gl::check("particle draw");
}

}  // namespace plume::render
