// SPDX-License-Identifier: MIT
#include <optional>

#include "Gl.h"
#include "plume/Error.h"
#include "plume/render/GeometryLayer.h"

namespace plume::render {

struct GeometryTarget::Impl {
    gl::RenderTarget target;             // colour, depth
    std::optional<gl::BindScope> bound;  // between begin() and end()
};

GeometryTarget::GeometryTarget() : mImpl(std::make_unique<Impl>()) {}
GeometryTarget::~GeometryTarget() = default;

void GeometryTarget::begin(int width, int height) {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
        throw plume::Error("geometry layer size " + std::to_string(width) + "x" +
                           std::to_string(height) + " is out of range");
    Impl& m = *mImpl;
    m.bound.reset();  // a begin() without end() (a pass threw): the earlier binding first
    if (!m.target.matches(width, height))
        m.target = gl::RenderTarget(
            "geometry layer", width, height,
            {{GL_COLOR_ATTACHMENT0, GL_RGBA8}, {GL_DEPTH_ATTACHMENT, GL_DEPTH_COMPONENT32F}});
    m.bound.emplace(m.target);
    const float clearColour[4] = {0, 0, 0, 0};
    const float clearDepth = 1.0f;
    glClearNamedFramebufferfv(m.target.framebuffer(), GL_COLOR, 0, clearColour);
    glClearNamedFramebufferfv(m.target.framebuffer(), GL_DEPTH, 0, &clearDepth);
    gl::check("geometry layer set-up");
}

void GeometryTarget::end() {
    mImpl->bound.reset();
}

unsigned GeometryTarget::framebuffer() const noexcept {
    return mImpl->target.framebuffer();
}

GeometryLayer GeometryTarget::layer() const noexcept {
    const gl::RenderTarget& t = mImpl->target;
    if (!t.framebuffer()) return {};
    return {t.texture(0), t.texture(1), t.width(), t.height()};
}

GeometryLayerPixels GeometryTarget::readBack() const {
    const Impl& m = *mImpl;
    GeometryLayerPixels p;
    p.width = m.target.width(), p.height = m.target.height();
    const std::size_t n = std::size_t(p.width) * std::size_t(p.height);
    p.rgba.resize(4 * n);
    p.depth.resize(n);
    if (!m.target.framebuffer()) return p;
    glFinish();
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(m.target.texture(0), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(p.rgba.size()),
                      p.rgba.data());
    glGetTextureImage(m.target.texture(1), 0, GL_DEPTH_COMPONENT, GL_FLOAT,
                      GLsizei(p.depth.size() * sizeof(float)), p.depth.data());
    gl::check("geometry layer read-back");
    return p;
}

}  // namespace plume::render
