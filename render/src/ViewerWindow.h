// SPDX-License-Identifier: MIT
// The viewer's window and its Dear ImGui context as owned values: GLFW set up and torn down
// with the window, ImGui's context and its GLFW + OpenGL 3 back ends with the context, in the
// right order whatever leaves the viewer (a return or an exception). Private to render/.
#pragma once
#include <string>

struct GLFWwindow;

namespace plume::render {

/// GLFW, one OpenGL 4.5 core window with its context current, vsync on. Move-only.
class ViewerWindow {
public:
    /// Throws plume::Error when there is no display (the message points to `plume render`) or
    /// no OpenGL 4.5 core context.
    ViewerWindow(int width, int height, const std::string& title);
    ~ViewerWindow();
    ViewerWindow(const ViewerWindow&) = delete;
    ViewerWindow& operator=(const ViewerWindow&) = delete;

    GLFWwindow* get() const noexcept { return mWindow; }
    bool shouldClose() const;
    void close();
    /// Framebuffer pixels (what GL draws into).
    void framebufferSize(int& width, int& height) const;
    void swapBuffers();

private:
    GLFWwindow* mWindow = nullptr;
};

/// ImGui's context, dark style, no imgui.ini, the GLFW and OpenGL 3 back ends. Move-only.
class ImGuiSession {
public:
    explicit ImGuiSession(const ViewerWindow& window);
    ~ImGuiSession();
    ImGuiSession(const ImGuiSession&) = delete;
    ImGuiSession& operator=(const ImGuiSession&) = delete;

    /// Polls the window's events and starts an ImGui frame.
    void beginFrame();
    /// Draws the frame's ImGui windows over what is in the framebuffer.
    void endFrame();
};

}  // namespace plume::render
