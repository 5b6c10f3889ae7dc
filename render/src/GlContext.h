// SPDX-License-Identifier: MIT
// A headless OpenGL 4.5 core context through EGL: surfaceless on Mesa (llvmpipe), the EGL
// device platform on NVIDIA. Rendering goes into framebuffer objects.
#pragma once
#include <epoxy/egl.h>

#include <string>

namespace plume::render {

class HeadlessContext {
  public:
    /// Creates and makes current. Throws plume::Error with what was tried.
    HeadlessContext();
    ~HeadlessContext();
    HeadlessContext(const HeadlessContext&) = delete;
    HeadlessContext& operator=(const HeadlessContext&) = delete;

    void makeCurrent();
    std::string renderer() const;  ///< GL_RENDERER, GL_VERSION

  private:
    EGLDisplay mDisplay = EGL_NO_DISPLAY;
    EGLContext mContext = EGL_NO_CONTEXT;
};

}  // namespace plume::render
