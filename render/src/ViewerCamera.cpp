// SPDX-License-Identifier: MIT
#include "ViewerCamera.h"

#include <epoxy/gl.h>  // before GLFW: epoxy must see GL first

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>

namespace plume::render {

ViewerCamera::ViewerCamera(GLFWwindow* window) : mWindow(window) {
    glfwGetCursorPos(mWindow, &mLastX, &mLastY);
}

bool ViewerCamera::update(Scene& scene, const FrameRenderer& renderer, double aspect) {
    double x = 0, y = 0;
    glfwGetCursorPos(mWindow, &x, &y);
    const double dx = x - mLastX, dy = y - mLastY;
    mLastX = x, mLastY = y;
    const ImGuiIO& io = ImGui::GetIO();
    if (io.WantCaptureMouse) return false;
    const bool left = glfwGetMouseButton(mWindow, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(mWindow, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    if (!left && !right && io.MouseWheel == 0) return false;
    double lo[3], hi[3], origin[3];
    renderer.bounds(scene, lo, hi, origin);
    Camera& cam = scene.camera;
    // Panning and zooming move from the fitted camera: fix its distance and target first.
    if (right || io.MouseWheel != 0) pinCamera(cam, lo, hi, origin, aspect);
    if (left) {
        cam.azimuthDeg -= 0.3 * dx;
        cam.elevationDeg = std::clamp(cam.elevationDeg + 0.3 * dy, -89.9, 89.9);
    }
    if (right) {
        const CameraBasis b = cameraBasis(cam);
        const double k = cam.distance * 0.0015;
        for (std::size_t a = 0; a < 3; ++a)
            (*cam.target)[a] += k * (-dx * b.right[a] + dy * b.up[a]);
    }
    if (io.MouseWheel != 0) cam.distance *= std::pow(0.9, io.MouseWheel);
    return io.MouseWheel != 0 || dx != 0 || dy != 0;
}

}  // namespace plume::render
