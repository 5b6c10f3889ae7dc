// SPDX-License-Identifier: MIT
// The viewer's window and its Dear ImGui context as owned values: GLFW set up and torn down
// with the window, ImGui's context and its GLFW + OpenGL 3 back ends with the context, in the
// right order whatever leaves the viewer (a return or an exception). Private to render/.
#pragma once
#include <string>
#include <vector>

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

/// A key press as GLFW reported it (GLFW_KEY_*, GLFW_MOD_* bits).
struct KeyPress {
    int key = 0, mods = 0;
};

/// ImGui's context, dark style, no imgui.ini, the GLFW and OpenGL 3 back ends. Move-only.
class ImGuiSession {
  public:
    explicit ImGuiSession(ViewerWindow& window);
    ~ImGuiSession();
    ImGuiSession(const ImGuiSession&) = delete;
    ImGuiSession& operator=(const ImGuiSession&) = delete;

    /// Polls the window's events and starts an ImGui frame.
    void beginFrame();
    /// Draws the frame's ImGui windows over what is in the framebuffer.
    void endFrame();
    /// The keys pressed since the last call, in order, when ImGui did not want the keyboard.
    /// Queued from GLFW's callback: ImGui 1.86 polls key states once a frame, so a tap shorter
    /// than a frame (5 fps on llvmpipe) would be lost.
    std::vector<KeyPress> takeKeyPresses();

  private:
    static void onKey(GLFWwindow* window, int key, int scancode, int action, int mods);
    std::vector<KeyPress> mPresses;
};

}  // namespace plume::render
