// SPDX-License-Identifier: MIT
#include "ViewerWindow.h"

#include <epoxy/gl.h>
// GLFW after epoxy: epoxy provides the GL declarations.
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <cstdlib>

#include "plume/Error.h"

namespace plume::render {

namespace {

void initGlfw() {
    if (glfwInit()) return;
    const char* display = std::getenv("DISPLAY");
    throw plume::Error(
        std::string("cannot open a window: ") +
        (display && *display ? "the X display " + std::string(display) + " refused"
                             : "no display (DISPLAY is not set)") +
        "; `plume render` makes pictures without a window, or run the viewer under xvfb-run");
}

}  // namespace

ViewerWindow::ViewerWindow(int width, int height, const std::string& title) {
    initGlfw();
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    mWindow = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!mWindow) {
        glfwTerminate();
        throw plume::Error("cannot create an OpenGL 4.5 core window");
    }
    glfwMakeContextCurrent(mWindow);
    glfwSwapInterval(1);
}

ViewerWindow::~ViewerWindow() {
    glfwDestroyWindow(mWindow);
    glfwTerminate();
}

bool ViewerWindow::shouldClose() const {
    return glfwWindowShouldClose(mWindow);
}
void ViewerWindow::close() {
    glfwSetWindowShouldClose(mWindow, GLFW_TRUE);
}
void ViewerWindow::framebufferSize(int& width, int& height) const {
    glfwGetFramebufferSize(mWindow, &width, &height);
}
void ViewerWindow::swapBuffers() {
    glfwSwapBuffers(mWindow);
}

ImGuiSession::ImGuiSession(ViewerWindow& window) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::StyleColorsDark();
    ImGui::GetIO().IniFilename = nullptr;  // never write imgui.ini into the user's folder
    ImGui_ImplGlfw_InitForOpenGL(window.get(), true);
    ImGui_ImplOpenGL3_Init("#version 450");
    glfwSetWindowUserPointer(window.get(), this);
    glfwSetKeyCallback(window.get(), &ImGuiSession::onKey);  // onKey passes every key on to ImGui
}

void ImGuiSession::onKey(GLFWwindow* window, int key, int scancode, int action, int mods) {
    ImGui_ImplGlfw_KeyCallback(window, key, scancode, action, mods);
    auto* self = static_cast<ImGuiSession*>(glfwGetWindowUserPointer(window));
    if (self && action != GLFW_RELEASE && !ImGui::GetIO().WantCaptureKeyboard)
        self->mPresses.push_back({key, mods});
}

std::vector<KeyPress> ImGuiSession::takeKeyPresses() {
    std::vector<KeyPress> out;
    out.swap(mPresses);
    return out;
}

ImGuiSession::~ImGuiSession() {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
}

void ImGuiSession::beginFrame() {
    glfwPollEvents();
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
}

void ImGuiSession::endFrame() {
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

}  // namespace plume::render
