// SPDX-License-Identifier: MIT
#include "plume/render/Headless.h"

#include "GlContext.h"
#include "plume/render/FrameRenderer.h"
#include "plume/render/VolumeRenderer.h"

namespace plume::render {

struct HeadlessRenderer::Impl {
    HeadlessContext context;  // first: made before and destroyed after the renderers
    std::unique_ptr<VolumeRenderer> volume;
    std::unique_ptr<FrameRenderer> frame;
    ~Impl() {
        try {
            context.makeCurrent();  // the renderers release their GL objects on this context
        } catch (...) {  // no context to release them on: the display goes, and they with it
        }
        frame.reset(), volume.reset();
    }
};

HeadlessRenderer::HeadlessRenderer() : mImpl(std::make_unique<Impl>()) {}
HeadlessRenderer::~HeadlessRenderer() = default;

VolumeRenderer& HeadlessRenderer::volume() {
    mImpl->context.makeCurrent();
    if (!mImpl->volume) mImpl->volume = std::make_unique<VolumeRenderer>();
    return *mImpl->volume;
}

FrameRenderer& HeadlessRenderer::frame() {
    mImpl->context.makeCurrent();
    if (!mImpl->frame) mImpl->frame = std::make_unique<FrameRenderer>();
    return *mImpl->frame;
}

void HeadlessRenderer::makeCurrent() {
    mImpl->context.makeCurrent();
}

std::string HeadlessRenderer::device() const {
    return mImpl->context.renderer();
}

}  // namespace plume::render
