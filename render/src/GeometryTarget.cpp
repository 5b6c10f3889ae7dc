// SPDX-License-Identifier: MIT
#include "Gl.h"
#include "plume/Error.h"
#include "plume/render/GeometryLayer.h"

namespace plume::render {

struct GeometryTarget::Impl {
    gl::Framebuffer fbo;
    gl::Texture colour, depth;
    int width = 0, height = 0;
    GLint previous = 0;
    GLint viewport[4] = {0, 0, 0, 0};
};

GeometryTarget::GeometryTarget() : mImpl(std::make_unique<Impl>()) {}
GeometryTarget::~GeometryTarget() = default;

void GeometryTarget::begin(int width, int height) {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
        throw plume::Error("geometry layer size " + std::to_string(width) + "x" + std::to_string(height) +
                           " is out of range");
    Impl& m = *mImpl;
    if (!m.fbo || m.width != width || m.height != height) {
        m.colour = gl::createTexture(GL_TEXTURE_2D);
        glTextureStorage2D(m.colour.get(), 1, GL_RGBA8, width, height);
        m.depth = gl::createTexture(GL_TEXTURE_2D);
        glTextureStorage2D(m.depth.get(), 1, GL_DEPTH_COMPONENT32F, width, height);
        for (GLuint t : {m.colour.get(), m.depth.get()}) {
            glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
            glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
            glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
            glTextureParameteri(t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        }
        GLuint fbo = 0;
        glCreateFramebuffers(1, &fbo);
        m.fbo = gl::Framebuffer(fbo);
        glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, m.colour.get(), 0);
        glNamedFramebufferTexture(fbo, GL_DEPTH_ATTACHMENT, m.depth.get(), 0);
        if (glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            throw plume::Error("the geometry layer framebuffer is incomplete");
        m.width = width, m.height = height;
    }
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &m.previous);
    glGetIntegerv(GL_VIEWPORT, m.viewport);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.fbo.get());
    glViewport(0, 0, width, height);
    const float clearColour[4] = {0, 0, 0, 0};
    const float clearDepth = 1.0f;
    glClearNamedFramebufferfv(m.fbo.get(), GL_COLOR, 0, clearColour);
    glClearNamedFramebufferfv(m.fbo.get(), GL_DEPTH, 0, &clearDepth);
    gl::check("geometry layer set-up");
}

void GeometryTarget::end() {
    Impl& m = *mImpl;
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(m.previous));
    glViewport(m.viewport[0], m.viewport[1], m.viewport[2], m.viewport[3]);
}

unsigned GeometryTarget::framebuffer() const noexcept { return mImpl->fbo.get(); }

GeometryLayer GeometryTarget::layer() const noexcept {
    return {mImpl->colour.get(), mImpl->depth.get(), mImpl->width, mImpl->height};
}

GeometryLayerPixels GeometryTarget::readBack() const {
    const Impl& m = *mImpl;
    GeometryLayerPixels p;
    p.width = m.width, p.height = m.height;
    const std::size_t n = std::size_t(m.width) * std::size_t(m.height);
    p.rgba.resize(4 * n);
    p.depth.resize(n);
    if (!m.fbo) return p;
    glFinish();
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(m.colour.get(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(p.rgba.size()), p.rgba.data());
    glGetTextureImage(m.depth.get(), 0, GL_DEPTH_COMPONENT, GL_FLOAT, GLsizei(p.depth.size() * sizeof(float)),
                      p.depth.data());
    gl::check("geometry layer read-back");
    return p;
}

}  // namespace plume::render
