// SPDX-License-Identifier: MIT
// The one owner of a headless OpenGL context (EGL: the first EGL device on NVIDIA and other
// drivers, Mesa's surfaceless platform without a GPU) and of the renderers drawn on it: what
// `plume render`, the benchmarks and the render tests use. GL-free header.
#pragma once
#include <memory>
#include <string>

namespace plume::render {

class VolumeRenderer;
class FrameRenderer;

/// Makes the context current on the constructing thread; the renderers are made on it on first
/// use (so it also serves code that needs only the context) and destroyed before it. volume()
/// and frame() make this context current again, so several may live on one thread (the tests'
/// static ones). Create, use and destroy it on one thread.
class HeadlessRenderer {
  public:
    /// Throws plume::Error with what was tried when no OpenGL 4.5 core context can be made.
    HeadlessRenderer();
    ~HeadlessRenderer();
    HeadlessRenderer(const HeadlessRenderer&) = delete;
    HeadlessRenderer& operator=(const HeadlessRenderer&) = delete;

    /// The volume raycaster alone (made on first call; throws as its constructor does).
    VolumeRenderer& volume();
    /// The frame renderer of every mode (made on first call, with a raycaster of its own).
    FrameRenderer& frame();
    /// Makes this context current on the calling thread (for GL calls of one's own).
    void makeCurrent();
    /// GL_RENDERER and the OpenGL version.
    std::string device() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

}  // namespace plume::render
