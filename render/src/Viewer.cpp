// SPDX-License-Identifier: MIT
#include "plume/render/Viewer.h"

#include <epoxy/gl.h>
// GLFW after epoxy: epoxy provides the GL declarations.
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>

#include "plume/Error.h"
#include "ViewerArrows.h"
#include "ViewerQuery.h"
#include "plume/render/ColourMap.h"
#include "plume/render/FrameRenderer.h"

namespace plume::render {

namespace {

using Clock = std::chrono::steady_clock;

struct Glfw {
    Glfw() {
        if (!glfwInit()) {
            const char* display = std::getenv("DISPLAY");
            throw plume::Error(std::string("cannot open a window: ") +
                               (display && *display ? "the X display " + std::string(display) + " refused"
                                                    : "no display (DISPLAY is not set)") +
                               "; `plume render` makes pictures without a window, or run the viewer "
                               "under xvfb-run");
        }
    }
    ~Glfw() { glfwTerminate(); }
};

ImU32 stateColour(cache::StepState s) {
    switch (s) {
        case cache::StepState::Ready: return IM_COL32(70, 180, 90, 255);
        case cache::StepState::Baking: return IM_COL32(230, 160, 40, 255);
        case cache::StepState::Loading: return IM_COL32(90, 150, 230, 255);
        case cache::StepState::Queued: return IM_COL32(150, 150, 170, 255);
        case cache::StepState::Failed: return IM_COL32(220, 50, 50, 255);
        case cache::StepState::Absent: break;
    }
    return IM_COL32(60, 60, 60, 255);
}

}  // namespace

namespace {

/// What a scene needs baked or read: a change means another cache (ViewerOptions::reopen).
std::string productsKey(const Scene& s) {
    const auto r = s.particleRequest();
    const AmbientOcclusion& ao = s.ambientOcclusion;  // AO is a product too: toggling it reopens the cache
    return std::string(s.needsDensity() ? "density;" : "") + (r ? "particles:" + r->colour + "|" + r->radius + "|" + r->tensor : "") +
           (ao.enabled ? ";ao:" + std::to_string(ao.samples) + "|" + std::to_string(ao.distance) + "|" +
                             std::to_string(s.particles.radius)
                       : "");
}

/// The particle panel: mode, attribute, range, radius, shading, depth silhouettes.
void particlePanel(Scene& scene, const std::vector<std::string>& attributes, FrameRenderer& renderer, bool& compare) {
    int mode = int(scene.mode);
    ImGui::RadioButton("volume", &mode, 0), ImGui::SameLine();
    ImGui::RadioButton("spheres", &mode, 1), ImGui::SameLine();
    ImGui::RadioButton("points", &mode, 2);
    scene.mode = RenderMode(mode);
    ParticleStyle& p = scene.particles;
    auto attributeCombo = [&](const char* label, std::string& value) {
        if (ImGui::BeginCombo(label, value.empty() ? "(none)" : value.c_str())) {
            if (ImGui::Selectable("(none)", value.empty())) value.clear();
            for (const std::string& a : attributes)
                if (ImGui::Selectable(a.c_str(), a == value)) value = a;
            ImGui::EndCombo();
        }
    };
    attributeCombo("colour by", p.colourAttribute);
    const auto range = renderer.particles().colourRange(scene);
    bool autoRange = !p.colourRange;
    if (ImGui::Checkbox("auto range", &autoRange)) p.colourRange = autoRange ? std::nullopt : std::optional(range);
    if (p.colourRange) {
        float r[2] = {float((*p.colourRange)[0]), float((*p.colourRange)[1])};
        const float speed = std::max(std::abs(r[1] - r[0]) * 0.005f, 1e-6f);
        if (ImGui::DragFloat2("range", r, speed) && r[0] < r[1]) p.colourRange = std::array<double, 2>{r[0], r[1]};
    } else {
        ImGui::Text("range %.4g .. %.4g", range[0], range[1]);
    }
    float radius = float(renderer.particles().radius(scene));
    if (ImGui::SliderFloat("radius", &radius, radius * 0.5f + 1e-9f, radius * 2.0f + 1e-9f, "%.4g", ImGuiSliderFlags_Logarithmic))
        p.radius = radius;
    attributeCombo("radius by", p.radiusAttribute);
    attributeCombo("tensor", p.tensorAttribute);
    int shading = int(p.shading);
    ImGui::RadioButton("flat##p", &shading, 0), ImGui::SameLine();
    ImGui::RadioButton("Phong##p", &shading, 1), ImGui::SameLine();
    ImGui::RadioButton("Gooch##p", &shading, 2);
    p.shading = Shading(shading);
    float pointSize = float(p.pointSize);
    ImGui::SliderFloat("point size", &pointSize, 1, 16, "%.0f px");
    p.pointSize = pointSize;
    ImGui::Checkbox("points | spheres side by side", &compare);
    ImGui::Checkbox("depth silhouettes", &scene.depthSilhouettes.enabled);
    float t = float(scene.depthSilhouettes.threshold);
    ImGui::SliderFloat("depth edge threshold", &t, 1e-4f, 1.0f, "%.4f", ImGuiSliderFlags_Logarithmic);
    scene.depthSilhouettes.threshold = t;
    ImGui::Text("%zu particles, %zu highlighted", renderer.particles().count(), renderer.particles().stats().highlighted);
}

/// The colour legend of the particle modes.
void legendWindow(const Scene& scene, FrameRenderer& renderer, float x, float y) {
    if (scene.mode == RenderMode::Volume || !renderer.particles().hasColour()) return;
    const ColourMap& map = colourMap(scene.particles.colourMap.empty() ? scene.colourMap : scene.particles.colourMap);
    const auto range = renderer.particles().colourRange(scene);
    ImGui::SetNextWindowPos(ImVec2(x, y), ImGuiCond_FirstUseEver);
    ImGui::Begin("Legend", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    ImGui::TextUnformatted(scene.particles.colourAttribute.c_str());
    ImDrawList* dl = ImGui::GetWindowDrawList();
    const ImVec2 p0 = ImGui::GetCursorScreenPos();
    const int n = 64;
    const float w = 220, h = 14;
    for (int i = 0; i < n; ++i) {
        const auto c = map.at((double(i) + 0.5) / n);
        dl->AddRectFilled(ImVec2(p0.x + w * float(i) / n, p0.y), ImVec2(p0.x + w * float(i + 1) / n + 1, p0.y + h),
                          IM_COL32(int(c[0] * 255), int(c[1] * 255), int(c[2] * 255), 255));
    }
    ImGui::Dummy(ImVec2(w, h));
    ImGui::Text("%-12.4g %30.4g", range[0], range[1]);
    ImGui::End();
}

}  // namespace

void runViewer(cache::StepCache& initialSteps, cache::DensityReference& reference, const ViewerOptions& options) {
    cache::StepCache* steps = &initialSteps;
    Glfw glfw;
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    GLFWwindow* window = glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
    if (!window) throw plume::Error("cannot create an OpenGL 4.5 core window");
    glfwMakeContextCurrent(window);
    glfwSwapInterval(1);

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::StyleColorsDark();
    ImGui::GetIO().IniFilename = nullptr;  // never write imgui.ini into the user's folder
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 450");

    Scene scene = options.scene;
    const cache::Playback initial = steps->playback();
    std::size_t current = initial.order.first;
    int direction = initial.direction;
    bool playing = options.play, loop = initial.order.loop, pingPong = initial.order.pingPong;
    float speed = float(initial.stepsPerSecond > 0 ? initial.stepsPerSecond : 10.0);
    float renderScale = 0.5f;
    const cache::BakedStep* shown = nullptr;
    std::shared_ptr<const cache::BakedStep> hold;
    std::string status, leavingError;
    std::vector<std::string> cacheWarnings;  // the latest few, shown in the cache panel (all go to stderr)
    double frameMs = 0, renderMs = 0;
    auto lastAdvance = Clock::now();
    std::size_t frames = 0;
    int colourIndex = 0;
    const auto& maps = colourMaps();
    for (std::size_t i = 0; i < maps.size(); ++i)
        if (maps[i].name == scene.colourMap) colourIndex = int(i);
    reference.setPlaying(playing);

    {
        FrameRenderer renderer;
        ViewerArrows arrows(options.arrows, options.kernelRadius);
        renderer.addGeometryPass([&](const Scene& sc, const ViewSetup& v, int, int) { arrows.draw(sc, v); });
        ViewerQuery query(options.query, options.initialQuery);
        bool compare = false;
        int aoSamples = scene.ambientOcclusion.samples;  // applied on release: each value is another AO product
        std::string products = productsKey(scene);
        auto applyPlayback = [&] {
            cache::Playback p = steps->playback();
            p.order.loop = loop, p.order.pingPong = pingPong;
            p.direction = direction;
            p.stepsPerSecond = speed;
            steps->setPlayback(p);
        };
        // A button that cannot write says why in the panel (issue 12); the viewer goes on.
        bool statusFailed = false;
        auto attempt = [&](const std::string& path, const std::function<void()>& write) {
            try {
                write();
                status = "wrote " + path, statusFailed = false;
            } catch (const std::exception& e) {
                status = e.what(), statusFailed = true;
            }
        };
        auto screenshot = [&](const std::string& path, int w, int h) {
            attempt(path, [&] { writePng(renderer.render(scene, w, h, reference.value()), path); });
        };
        double lastX = 0, lastY = 0;
        glfwGetCursorPos(window, &lastX, &lastY);
        while (!glfwWindowShouldClose(window)) {
            const auto frameStart = Clock::now();
            glfwPollEvents();
            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            ImGui::NewFrame();
            ImGuiIO& io = ImGui::GetIO();

            int fbw = 0, fbh = 0;
            glfwGetFramebufferSize(window, &fbw, &fbh);
            const double aspect = fbh > 0 ? double(fbw) / double(fbh) : 1.0;

            // Camera: left drag orbits, right drag pans, wheel zooms.
            double x = 0, y = 0;
            glfwGetCursorPos(window, &x, &y);
            const double dx = x - lastX, dy = y - lastY;
            lastX = x, lastY = y;
            double lo[3], hi[3], origin[3];
            renderer.bounds(scene, lo, hi, origin);
            if (!io.WantCaptureMouse) {
                Camera& cam = scene.camera;
                if (cam.distance <= 0 && (io.MouseWheel != 0 || glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT)))
                    cam.distance = fitDistance(scene, lo, hi, aspect);
                if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
                    cam.azimuthDeg -= 0.3 * dx;
                    cam.elevationDeg = std::clamp(cam.elevationDeg + 0.3 * dy, -89.0, 89.0);
                }
                if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS) {
                    if (!cam.target)
                        cam.target = std::array<double, 3>{origin[0] + 0.5 * (lo[0] + hi[0]), origin[1] + 0.5 * (lo[1] + hi[1]),
                                                           origin[2] + 0.5 * (lo[2] + hi[2])};
                    const double az = cam.azimuthDeg * M_PI / 180, el = cam.elevationDeg * M_PI / 180;
                    const double right[3] = {-std::sin(az), std::cos(az), 0};
                    const double up[3] = {-std::sin(el) * std::cos(az), -std::sin(el) * std::sin(az), std::cos(el)};
                    const double k = cam.distance * 0.0015;
                    for (int a = 0; a < 3; ++a) (*cam.target)[std::size_t(a)] += k * (-dx * right[a] + dy * up[a]);
                }
                if (io.MouseWheel != 0) cam.distance *= std::pow(0.9, io.MouseWheel);
            }
            // Issue 20: a coarser ray step and resolution while the camera moves (Scene::motion).
            const bool moving = scene.motion.enabled && !io.WantCaptureMouse && (io.MouseWheel != 0 ||
                ((dx != 0 || dy != 0) && (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) || glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT))));

            // A mode or attribute switch that needs other products: another cache makes them.
            if (options.reopen && productsKey(scene) != products) {
                products = productsKey(scene);
                steps = &options.reopen(scene);
                shown = nullptr;
            }

            // Playback: the playhead moves at the target rate once the step it is on is ready;
            // the window never waits for a bake.
            cache::StepView view = steps->request(current);
            if (playing && view.state != cache::StepView::State::Pending &&
                std::chrono::duration<double>(Clock::now() - lastAdvance).count() >= 1.0 / std::max(speed, 0.1f)) {
                int d = direction;
                if (const auto next = steps->playback().order.next(current, d)) {
                    current = *next, direction = d;
                    view = steps->request(current);
                } else {
                    playing = false;
                    reference.setPlaying(false);
                }
                lastAdvance = Clock::now();
            }
            if (view.data && view.data.get() != shown) {
                hold = view.data;
                shown = hold.get();
                renderer.upload(*hold);
                reference.noteStep(hold->meta.maxDensity);
            }
            arrows.update(scene, shown);
            query.update(shown, renderer);

            // Panels.
            ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
            ImGui::Begin("Scene");
            if (ImGui::BeginCombo("colour map", maps[std::size_t(colourIndex)].name.c_str())) {
                for (std::size_t i = 0; i < maps.size(); ++i)
                    if (ImGui::Selectable(maps[i].name.c_str(), int(i) == colourIndex)) colourIndex = int(i);
                ImGui::EndCombo();
            }
            scene.colourMap = maps[std::size_t(colourIndex)].name;
            float e[4] = {float(scene.emphasis.rhoMin), float(scene.emphasis.rhoMax), float(scene.emphasis.alpha1),
                          float(scene.emphasis.alpha2)};
            ImGui::SliderFloat("rho min", &e[0], 0, 1);
            ImGui::SliderFloat("rho max", &e[1], 0, 1);
            ImGui::SliderFloat("alpha 1", &e[2], 0, 1);
            ImGui::SliderFloat("alpha 2", &e[3], 0, 1);
            e[1] = std::max(e[1], e[0]);
            scene.emphasis = {e[0], e[1], e[2], e[3]};
            int shading = int(scene.shading);
            ImGui::RadioButton("none", &shading, 0), ImGui::SameLine();
            ImGui::RadioButton("Phong", &shading, 1), ImGui::SameLine();
            ImGui::RadioButton("Gooch", &shading, 2);
            scene.shading = Shading(shading);
            ImGui::Checkbox("silhouettes", &scene.silhouettes);
            float threshold = float(scene.silhouetteThreshold), stepVox = float(scene.rayStep);
            ImGui::SliderFloat("edge threshold", &threshold, 0, 1);
            ImGui::SliderFloat("ray step (voxels)", &stepVox, 0.1f, 4.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
            scene.silhouetteThreshold = threshold, scene.rayStep = stepVox;
            ImGui::Checkbox("empty-space skipping", &scene.emptySpaceSkipping);
            float bg[3] = {float(scene.background[0]), float(scene.background[1]), float(scene.background[2])};
            ImGui::ColorEdit3("background", bg);
            scene.background = {bg[0], bg[1], bg[2]};
            ImGui::SliderFloat("render scale", &renderScale, 0.2f, 1.0f, "%.2f");
            if (ImGui::CollapsingHeader("particles", ImGuiTreeNodeFlags_DefaultOpen))
                particlePanel(scene, options.attributes, renderer, compare);
            if (ImGui::CollapsingHeader("trajectory arrows", options.scene.arrows.enabled ? ImGuiTreeNodeFlags_DefaultOpen : 0))
                arrows.panel(scene);
            if (ImGui::CollapsingHeader("ambient occlusion")) {
                ImGui::Checkbox("ambient occlusion", &scene.ambientOcclusion.enabled);
                float strength = float(scene.ambientOcclusion.strength);
                if (ImGui::SliderFloat("AO strength", &strength, 0.0f, 1.0f)) scene.ambientOcclusion.strength = strength;
                ImGui::SliderInt("AO directions", &aoSamples, 1, 128, "%d", ImGuiSliderFlags_Logarithmic);
                if (ImGui::IsItemDeactivatedAfterEdit()) scene.ambientOcclusion.samples = std::max(aoSamples, 1);
                ImGui::TextDisabled("computed per step when on (cached on disk); strength needs no rebake");
            }
            if (ImGui::CollapsingHeader("find particles", query.startsOpen() ? ImGuiTreeNodeFlags_DefaultOpen : 0))
                query.panel();
            ImGui::Text("gradient: %s", options.gradientBaked ? "baked" : "central differences");
            ImGui::Text("normalisation %.4g (%s)%s", reference.value(), cache::sourceName(reference.source()),
                        reference.pending() != reference.value() ? ", newer on pause" : "");
            if (ImGui::Button("update normalisation")) reference.refresh();
            if (ImGui::Button("screenshot")) screenshot(options.screenshot.empty() ? defaultScreenshot : options.screenshot, fbw, fbh);
            ImGui::SameLine();
            if (ImGui::Button("save scene")) attempt(options.sceneFile, [&] { saveScene(scene, options.sceneFile); });
            if (statusFailed) ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "%s", status.c_str());
            else if (!status.empty()) ImGui::TextUnformatted(status.c_str());
            ImGui::End();

            const cache::StepCacheStats st = steps->stats();
            ImGui::SetNextWindowPos(ImVec2(float(fbw) - 330, 10), ImGuiCond_FirstUseEver);
            ImGui::Begin("Cache", nullptr, ImGuiWindowFlags_AlwaysAutoResize);  // its lines are never clipped
            ImGui::Text("resident %.1f / %.1f MiB (%zu steps)", double(st.residentBytes) / 1048576.0,
                        double(st.budgetBytes) / 1048576.0, st.residentSteps);
            ImGui::Text("hits %llu  misses %llu  evictions %llu", static_cast<unsigned long long>(st.hits),
                        static_cast<unsigned long long>(st.misses), static_cast<unsigned long long>(st.evictions));
            ImGui::Text("prefetch depth %zu  queues io %zu / bake %zu", st.prefetchDepth, st.ioQueue, st.computeQueue);
            ImGui::Text("load %.0f ms  read %.0f ms  bake %.0f ms", 1e3 * st.loadSeconds, 1e3 * st.readSeconds, 1e3 * st.bakeSeconds);
            ImGui::Text("frame %.1f ms  volume %.1f ms", frameMs, renderMs);
            // Damaged entries being rebaked, a cache that cannot be written: said, never silent.
            for (std::string& w : steps->takeWarnings()) {
                std::fprintf(stderr, "warning: %s\n", w.c_str());
                cacheWarnings.push_back(std::move(w));
                if (cacheWarnings.size() > 3) cacheWarnings.erase(cacheWarnings.begin());
            }
            ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + 310.0f);
            for (const std::string& w : cacheWarnings) ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1.0f), "%s", w.c_str());
            ImGui::PopTextWrapPos();
            ImGui::End();

            legendWindow(scene, renderer, float(fbw) - 260, float(fbh) - 200);
            ImGui::SetNextWindowPos(ImVec2(10, float(fbh) - 120), ImGuiCond_FirstUseEver);
            ImGui::SetNextWindowSize(ImVec2(float(fbw) - 20, 110), ImGuiCond_FirstUseEver);
            ImGui::Begin("Timeline");
            if (ImGui::Button(playing ? "pause" : "play")) {
                playing = !playing;
                reference.setPlaying(playing);
                lastAdvance = Clock::now();
            }
            ImGui::SameLine();
            bool changed = false;
            if (ImGui::Button(direction > 0 ? "forward" : "backward")) direction = -direction, changed = true;
            ImGui::SameLine();
            changed |= ImGui::Checkbox("loop", &loop);
            ImGui::SameLine();
            changed |= ImGui::Checkbox("ping-pong", &pingPong);
            ImGui::SameLine();
            ImGui::SetNextItemWidth(150);
            changed |= ImGui::SliderFloat("steps/s", &speed, 0.5f, 60.0f, "%.1f");
            if (changed) applyPlayback();
            const cache::PlayOrder order = steps->playback().order;
            int scrub = int(current);
            ImGui::SetNextItemWidth(-1);
            if (ImGui::SliderInt("##step", &scrub, int(order.first), int(order.last))) current = std::size_t(scrub);
            // One cell per step: absent, queued, loading, baking, ready, failed.
            ImDrawList* dl = ImGui::GetWindowDrawList();
            const ImVec2 p0 = ImGui::GetCursorScreenPos();
            const float w = ImGui::GetContentRegionAvail().x, cell = w / float(order.size());
            for (std::size_t s = order.first; s <= order.last; ++s) {
                const float x0 = p0.x + cell * float(s - order.first);
                dl->AddRectFilled(ImVec2(x0, p0.y), ImVec2(x0 + std::max(cell - 1, 1.0f), p0.y + 10), stateColour(steps->state(s)));
            }
            ImGui::Dummy(ImVec2(w, 12));
            ImGui::Text("step %zu%s", current,
                        view.state == cache::StepView::State::Ready     ? ""
                        : view.state == cache::StepView::State::Failed ? (" failed: " + view.error).c_str()
                        : view.data                                    ? (" pending, showing " + std::to_string(view.shown)).c_str()
                                                                       : " pending");
            ImGui::End();

            // The volume under the panels.
            const auto tr = Clock::now();
            glBindFramebuffer(GL_FRAMEBUFFER, 0);
            glViewport(0, 0, fbw, fbh);
            glClearColor(float(scene.background[0]), float(scene.background[1]), float(scene.background[2]), 1);
            glClear(GL_COLOR_BUFFER_BIT);
            const float drawScale = renderScale * (moving ? float(scene.motion.scale) : 1.0f);
            const int rw = std::max(1, int(float(fbw) * drawScale)), rh = std::max(1, int(float(fbh) * drawScale));
            if (shown && compare && scene.mode != RenderMode::Volume) {
                // The papers' comparison: the point cloud left, the spheres right, one camera.
                Scene left = scene, right = scene;
                left.mode = RenderMode::Points, right.mode = RenderMode::Spheres;
                renderer.draw(left, std::max(1, rw / 2), rh, reference.value());
                renderer.blitToCurrent(0, 0, fbw / 2, fbh);
                renderer.draw(right, std::max(1, rw / 2), rh, reference.value());
                renderer.blitToCurrent(fbw / 2, 0, fbw - fbw / 2, fbh);
            } else if (shown) {
                renderer.draw(moving ? whileMoving(scene) : scene, rw, rh, reference.value());
                renderer.blitToCurrent(0, 0, fbw, fbh);
            }
            renderMs = 1e3 * std::chrono::duration<double>(Clock::now() - tr).count();
            ImGui::Render();
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
            glfwSwapBuffers(window);
            frameMs = 1e3 * std::chrono::duration<double>(Clock::now() - frameStart).count();
            if (options.exitAfterFrames && ++frames >= options.exitAfterFrames) break;
        }
        if (!options.screenshot.empty() && options.exitAfterFrames) {
            int fbw = 0, fbh = 0;
            glfwGetFramebufferSize(window, &fbw, &fbh);
            screenshot(options.screenshot, fbw, fbh);
            if (statusFailed) leavingError = status;
        }
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    if (!leavingError.empty()) throw plume::Error(leavingError);  // scripts get exit status 1
}

}  // namespace plume::render
