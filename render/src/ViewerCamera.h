// SPDX-License-Identifier: MIT
// The viewer's orbit camera under the mouse: left drag orbits, right drag pans, the wheel
// zooms; and the reset and axis views the keyboard and the view panel reach. Acts on the
// scene's Camera only. Private to render/.
#pragma once
#include "plume/render/FrameRenderer.h"
#include "plume/render/Framing.h"
#include "plume/render/Scene.h"

struct GLFWwindow;

namespace plume::render {

class ViewerCamera {
  public:
    explicit ViewerCamera(GLFWwindow* window);

    /// Once per frame: the mouse's moves since the last frame, unless ImGui wants the mouse.
    /// `aspect` is the picture's width / height. Returns whether the camera moved this frame
    /// (a drag that moved the mouse, or the wheel): the frame is then drawn at Scene::motion.
    bool update(Scene& scene, const FrameRenderer& renderer, double aspect);

  private:
    GLFWwindow* mWindow;
    double mLastX = 0, mLastY = 0;
};

}  // namespace plume::render
