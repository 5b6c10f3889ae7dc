// SPDX-License-Identifier: MIT
#include "plume/render/ArrowRenderer.h"

#include <cmath>

#include "Gl.h"
#include "ShaderPrograms.h"
#include "plume/Error.h"

namespace plume::render {

struct ArrowRenderer::Impl {
    gl::Program program;
    gl::VertexArray vao;
    gl::Buffer buffer;
    std::size_t count = 0, window = 0;
};

ArrowRenderer::ArrowRenderer() : mImpl(std::make_unique<Impl>()) {
    if (epoxy_gl_version() < 45) throw plume::Error("the arrow renderer needs OpenGL 4.5 core");
    mImpl->program = gl::Program(shaders::program("arrow"));
    GLuint vao = 0;
    glCreateVertexArrays(1, &vao);
    mImpl->vao = gl::VertexArray(vao);
    gl::check("arrow renderer set-up");
}

ArrowRenderer::~ArrowRenderer() = default;

std::size_t ArrowRenderer::arrows() const noexcept {
    return mImpl->count;
}

void ArrowRenderer::upload(const cache::TrajectoryArrows& a) {
    Impl& m = *mImpl;
    m.count = a.window >= 2 ? a.count() : 0;
    m.window = a.window;
    if (m.count == 0) return;
    if (a.xyz.size() != 3 * a.window * a.count())
        throw plume::Error("arrows: positions do not match the arrow count");
    GLuint b = 0;
    glCreateBuffers(1, &b);
    m.buffer = gl::Buffer(b);
    glNamedBufferStorage(b, GLsizeiptr(a.xyz.size() * sizeof(float)), a.xyz.data(), 0);
    gl::check("arrow upload");
}

void ArrowRenderer::draw(const ViewSetup& view, const ArrowStyle& style) {
    Impl& m = *mImpl;
    if (!(style.width > 0) || !std::isfinite(style.width))
        throw plume::Error("arrows: the width must be > 0");
    if (m.count == 0) return;
    const gl::Program& p = m.program;
    const double hw = 0.5 * style.width, head = std::max(style.headSize, 1.0) * style.width;
    p.setMatrix("uViewProj", view.viewProj);
    p.set("uEye", float(view.eye[0]), float(view.eye[1]), float(view.eye[2]));
    p.set("uWindow", GLint(m.window));
    p.set("uHalfWidth", float(hw));
    p.set("uHeadLength", float(head));
    p.set("uHeadHalfWidth", float(0.5 * head));
    p.set("uOutline", float(style.outline * style.width));
    const auto& c = style.colour;
    p.set("uColour", float(c[0]), float(c[1]), float(c[2]));
    p.set("uOutlineColour", float(0.25 * c[0]), float(0.25 * c[1]), float(0.25 * c[2]));
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glUseProgram(p.get());
    glBindVertexArray(m.vao.get());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, m.buffer.get());
    glDrawArraysInstanced(GL_TRIANGLES, 0, GLsizei(6 * (m.window - 1) + 3), GLsizei(m.count));
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, 0);
    glBindVertexArray(0);
    glUseProgram(0);
    glDisable(GL_DEPTH_TEST);
    gl::check("arrow draw");
}

ArrowStyle arrowStyle(const ArrowSettings& a, double radius) {
    ArrowStyle s;
    s.width = arrowWidth(a, radius);
    s.headSize = a.headSize;
    s.colour = a.colour;
    return s;
}

GeometryLayer drawArrowLayer(ArrowRenderer& arrows, GeometryTarget& target,
                             const VolumeRenderer& volume, const Scene& scene,
                             const ArrowStyle& style, int width, int height) {
    double lo[3], hi[3], origin[3];
    volume.bounds(lo, hi, origin);
    const ViewSetup view = viewFor(scene, lo, hi, origin, double(width) / double(height));
    target.begin(width, height);
    try {
        arrows.draw(view, style);
    } catch (...) {
        target.end();
        throw;
    }
    target.end();
    return target.layer();
}

}  // namespace plume::render
