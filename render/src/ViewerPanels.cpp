// SPDX-License-Identifier: MIT
#include "ViewerPanels.h"

#include <epoxy/gl.h>  // before GLFW: epoxy must see GL first

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "plume/Bytes.h"
#include "plume/render/ColourMap.h"

namespace plume::render {

namespace {

void attributeCombo(const char* label, std::string& value,
                    const std::vector<std::string>& attributes) {
    if (!ImGui::BeginCombo(label, value.empty() ? "(none)" : value.c_str())) return;
    if (ImGui::Selectable("(none)", value.empty())) value.clear();
    for (const std::string& a : attributes)
        if (ImGui::Selectable(a.c_str(), a == value)) value = a;
    ImGui::EndCombo();
}

/// Attribute, range, radius, shading, depth silhouettes.
void particlePanel(Scene& scene, const std::vector<std::string>& attributes,
                   FrameRenderer& renderer, bool& compare) {
    ParticleStyle& p = scene.particles;
    attributeCombo("colour by", p.colourAttribute, attributes);
    if (scene.mode == RenderMode::Volume && !p.colourAttribute.empty()) {
        ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.75f, 0.3f, 1.0f));
        ImGui::TextWrapped(
            "colour by is not supported in volume mode yet: the volume is coloured by its density");
        ImGui::PopStyleColor();
    }
    const auto range = renderer.particles().colourRange(scene);
    bool autoRange = !p.colourRange;
    if (ImGui::Checkbox("auto range", &autoRange))
        p.colourRange = autoRange ? std::nullopt : std::optional(range);
    if (p.colourRange) {
        float r[2] = {float((*p.colourRange)[0]), float((*p.colourRange)[1])};
        const float speed = std::max(std::abs(r[1] - r[0]) * 0.005f, 1e-6f);
        if (ImGui::DragFloat2("range", r, speed) && r[0] < r[1])
            p.colourRange = std::array<double, 2>{r[0], r[1]};
    } else {
        int autoRangeMode = int(p.autoRange);
        ImGui::RadioButton("1st-99th percentile", &autoRangeMode, int(AutoRange::Percentiles)),
            ImGui::SameLine();
        ImGui::RadioButton("min-max", &autoRangeMode, int(AutoRange::MinMax));
        p.autoRange = AutoRange(autoRangeMode);
        ImGui::Text("range %.4g .. %.4g", range[0], range[1]);
    }
    float radius = float(renderer.particles().radius(scene));
    if (ImGui::SliderFloat("radius", &radius, radius * 0.5f + 1e-9f, radius * 2.0f + 1e-9f, "%.4g",
                           ImGuiSliderFlags_Logarithmic))
        p.radius = radius;
    attributeCombo("radius by", p.radiusAttribute, attributes);
    attributeCombo("tensor", p.tensorAttribute, attributes);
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
    ImGui::SliderFloat("depth edge threshold", &t, 1e-4f, 1.0f, "%.4f",
                       ImGuiSliderFlags_Logarithmic);
    scene.depthSilhouettes.threshold = t;
    ImGui::Text("%zu particles, %zu highlighted", renderer.particles().count(),
                renderer.particles().stats().highlighted);
}

/// Colour map, range of emphasis, shading, silhouettes, ray step, skipping, background, scale.
void volumePanel(Scene& scene, ViewerUi& ui) {
    const auto& maps = colourMaps();
    if (ImGui::BeginCombo("colour map", maps[std::size_t(ui.colourIndex)].name.c_str())) {
        for (std::size_t i = 0; i < maps.size(); ++i)
            if (ImGui::Selectable(maps[i].name.c_str(), int(i) == ui.colourIndex))
                ui.colourIndex = int(i);
        ImGui::EndCombo();
    }
    scene.colourMap = maps[std::size_t(ui.colourIndex)].name;
    float e[4] = {float(scene.emphasis.rhoMin), float(scene.emphasis.rhoMax),
                  float(scene.emphasis.alpha1), float(scene.emphasis.alpha2)};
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
    ImGui::SliderFloat("ray step (voxels)", &stepVox, 0.1f, 4.0f, "%.2f",
                       ImGuiSliderFlags_Logarithmic);
    scene.silhouetteThreshold = threshold, scene.rayStep = stepVox;
    ImGui::Checkbox("empty-space skipping", &scene.emptySpaceSkipping);
}

/// Camera reset and axis views, overlays, background, render scale.
void viewPanel(Scene& scene, ViewerUi& ui, PanelActions& act) {
    act.resetCamera |= ImGui::Button("reset camera (r)");
    ImGui::SameLine();
    ImGui::TextDisabled("fit the data");
    ImGui::AlignTextToFramePadding();
    ImGui::TextUnformatted("look along");
    for (const ViewDirection d :
         {ViewDirection::PlusX, ViewDirection::MinusX, ViewDirection::PlusY, ViewDirection::MinusY,
          ViewDirection::PlusZ, ViewDirection::MinusZ, ViewDirection::Iso}) {
        ImGui::SameLine(0, 4.0f);
        if (ImGui::Button(viewDirectionName(d))) act.view = d;
    }
    ImGui::Checkbox("time label (t)", &scene.overlays.timeLabel), ImGui::SameLine();
    ImGui::Checkbox("axes (a)", &scene.overlays.axes), ImGui::SameLine();
    ImGui::Checkbox("outline (b)", &scene.overlays.outline);
    float bg[3] = {float(scene.background[0]), float(scene.background[1]),
                   float(scene.background[2])};
    ImGui::ColorEdit3("background", bg);
    scene.background = {bg[0], bg[1], bg[2]};
    ImGui::SliderFloat("render scale", &ui.renderScale, 0.2f, 1.0f, "%.2f");
}

void occlusionPanel(Scene& scene, ViewerUi& ui) {
    // Its own label: the section header's would give both one ImGui ID, and the box could not be
    // ticked.
    ImGui::Checkbox("compute and show AO", &scene.ambientOcclusion.enabled);
    float strength = float(scene.ambientOcclusion.strength);
    if (ImGui::SliderFloat("AO strength", &strength, 0.0f, 1.0f))
        scene.ambientOcclusion.strength = strength;
    ImGui::SliderInt("AO directions", &ui.aoSamples, 1, 128, "%d", ImGuiSliderFlags_Logarithmic);
    if (ImGui::IsItemDeactivatedAfterEdit())
        scene.ambientOcclusion.samples = std::max(ui.aoSamples, 1);
    ImGui::PushStyleColor(ImGuiCol_Text,
                          ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));  // wrapped, never cut
    ImGui::TextWrapped("computed per step when on (cached on disk); strength needs no rebake");
    ImGui::PopStyleColor();
}

void cacheSection(cache::StepCache& steps, ViewerUi& ui, FrameRenderer& renderer) {
    const cache::StepCacheStats st = steps.stats();
    ImGui::TextWrapped("resident %.1f / %.1f MiB (%zu steps)",
                       plume::toMiB(double(st.residentBytes)), plume::toMiB(double(st.budgetBytes)),
                       st.residentSteps);
    ImGui::TextWrapped(
        "hits %llu  misses %llu  evictions %llu", static_cast<unsigned long long>(st.hits),
        static_cast<unsigned long long>(st.misses), static_cast<unsigned long long>(st.evictions));
    ImGui::TextWrapped("prefetch depth %zu  queues io %zu / bake %zu", st.prefetchDepth, st.ioQueue,
                       st.computeQueue);
    ImGui::TextWrapped("load %.0f ms  read %.0f ms  bake %.0f ms", 1e3 * st.loadSeconds,
                       1e3 * st.readSeconds, 1e3 * st.bakeSeconds);
    ImGui::TextWrapped("frame %.1f ms  picture %.1f ms", ui.frameMs, ui.renderMs);
    ImGui::TextWrapped("%s", gpuResidencyLine(renderer.volume().residency()).c_str());
}

/// Damaged entries being rebaked, a cache that cannot be written: said, never silent (stderr,
/// and the latest few under the buttons).
void cacheWarnings(cache::StepCache& steps, ViewerUi& ui) {
    for (std::string& w : steps.takeWarnings()) {
        std::fprintf(stderr, "warning: %s\n", w.c_str());
        ui.cacheWarnings.push_back(std::move(w));
        if (ui.cacheWarnings.size() > 3) ui.cacheWarnings.erase(ui.cacheWarnings.begin());
    }
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.75f, 0.3f, 1.0f));
    for (const std::string& w : ui.cacheWarnings) ImGui::TextWrapped("%s", w.c_str());
    if (!ui.gpuWarning.empty()) ImGui::TextWrapped("%s", ui.gpuWarning.c_str());
    ImGui::PopStyleColor();
}

/// Screenshot, save scene, help, and what the last of them did.
void buttonRow(ViewerUi& ui, PanelActions& act) {
    act.screenshot = ImGui::Button("screenshot (s)");
    ImGui::SameLine();
    act.saveScene = ImGui::Button("save scene");
    ImGui::SameLine();
    if (ImGui::Button("help (h)")) ui.help = !ui.help;
    if (ui.status.empty()) return;
    ImGui::PushStyleColor(ImGuiCol_Text, ui.statusFailed ? ImVec4(1.0f, 0.45f, 0.4f, 1.0f)
                                                         : ImVec4(0.6f, 0.9f, 0.6f, 1.0f));
    ImGui::TextWrapped("%s", ui.status.c_str());
    ImGui::PopStyleColor();
}

}  // namespace

ViewerLayout viewerLayout(int width, int height) {
    ViewerLayout l;
    l.sideWidth = std::clamp(0.27f * float(width), std::min(300.0f, 0.45f * float(width)), 420.0f);
    l.timelineHeight = 104;
    l.pictureX = int(l.sideWidth), l.pictureY = 0;
    l.pictureWidth = std::max(1, width - l.pictureX);
    l.pictureHeight = std::max(1, height - int(l.timelineHeight));
    return l;
}

std::string normalisationLine(const cache::DensityReference& r, std::optional<double> preview) {
    char line[160];
    if (preview)
        std::snprintf(line, sizeof line, "normalisation %.4g (the preview's own maximum)",
                      *preview);
    else
        std::snprintf(line, sizeof line, "normalisation %.4g (%s)%s", r.value(),
                      cache::sourceName(r.source()),
                      r.pending() != r.value() ? ", newer on pause" : "");
    return line;
}

PanelActions sideBar(PanelContext& c, cache::StepCache& steps, const ViewerLayout& layout) {
    PanelActions act;
    const ImGuiWindowFlags fixed = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                   ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings |
                                   ImGuiWindowFlags_NoTitleBar;
    ImGui::SetNextWindowPos(ImVec2(0, 0), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(layout.sideWidth, float(layout.pictureHeight)),
                             ImGuiCond_Always);
    ImGui::Begin("Plume", nullptr, fixed);
    // Widgets leave the labels room for their full text (issue 19: "edge thres", "render sca").
    ImGui::PushItemWidth(std::max(layout.sideWidth - 200.0f, 100.0f));
    buttonRow(c.ui, act);
    cacheWarnings(steps, c.ui);
    int mode = int(c.scene.mode);
    ImGui::RadioButton("volume", &mode, 0), ImGui::SameLine();
    ImGui::RadioButton("spheres", &mode, 1), ImGui::SameLine();
    ImGui::RadioButton("points", &mode, 2);
    c.scene.mode = RenderMode(mode);
    if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen))
        viewPanel(c.scene, c.ui, act);
    if (ImGui::CollapsingHeader(
            "Volume", c.scene.mode == RenderMode::Volume ? ImGuiTreeNodeFlags_DefaultOpen : 0)) {
        volumePanel(c.scene, c.ui);
        ImGui::TextWrapped("gradient: %s",
                           c.options.gradientBaked ? "baked" : "central differences");
        ImGui::TextWrapped("%s", normalisationLine(c.reference, c.previewReference).c_str());
        if (ImGui::Button("update normalisation")) c.reference.refresh();
    }
    if (ImGui::CollapsingHeader(
            "Particles", c.scene.mode != RenderMode::Volume ? ImGuiTreeNodeFlags_DefaultOpen : 0))
        particlePanel(c.scene, c.options.attributes, c.renderer, c.ui.compare);
    if (ImGui::CollapsingHeader("Trajectory arrows", c.options.scene.arrows.enabled
                                                         ? ImGuiTreeNodeFlags_DefaultOpen
                                                         : 0))
        c.arrows.panel(c.scene);
    if (ImGui::CollapsingHeader("Ambient occlusion")) occlusionPanel(c.scene, c.ui);
    if (ImGui::CollapsingHeader("Find particles",
                                c.query.startsOpen() ? ImGuiTreeNodeFlags_DefaultOpen : 0))
        c.query.panel();
    if (ImGui::CollapsingHeader("Cache")) cacheSection(steps, c.ui, c.renderer);
    ImGui::PopItemWidth();
    ImGui::End();
    return act;
}

std::string gpuResidencyLine(const GpuResidency& g) {
    const std::string budget =
        g.budgetBytes ? plume::formatBytes(double(g.budgetBytes)) : std::string("0 (one step)");
    char b[256];
    std::snprintf(b, sizeof b,
                  "GPU: %zu step%s resident, %.1f MiB of %s, uploads %llu (mean %.1f ms), %llu "
                  "shown without upload, %llu evictions",
                  g.residentSteps, g.residentSteps == 1 ? "" : "s",
                  plume::toMiB(double(g.residentBytes)), budget.c_str(),
                  static_cast<unsigned long long>(g.uploads),
                  g.uploads ? 1e3 * g.uploadSeconds / double(g.uploads) : 0.0,
                  static_cast<unsigned long long>(g.residentShows),
                  static_cast<unsigned long long>(g.evictions));
    return b;
}

std::string gpuOverBudgetText(std::size_t step, const GpuResidency& g) {
    return "step " + std::to_string(step) + "'s volume needs " +
           plume::formatBytes(double(g.overBudgetBytes)) + " on the GPU, more than --gpu-memory (" +
           plume::formatBytes(double(g.budgetBytes)) +
           "): it is shown alone, over the budget, and no other step stays resident; raise "
           "--gpu-memory to keep steps resident";
}

void legendWindow(const Scene& scene, FrameRenderer& renderer, const std::string& label,
                  const ViewerLayout& layout) {
    if (scene.mode == RenderMode::Volume || !renderer.particles().hasColour()) return;
    const ColourMap& map =
        colourMap(scene.particles.colourMap.empty() ? scene.colourMap : scene.particles.colourMap);
    const auto range = renderer.particles().colourRange(scene);
    // Anchored to the picture's bottom right corner: never off the screen, never under a panel.
    ImGui::SetNextWindowPos(
        ImVec2(float(layout.pictureX + layout.pictureWidth) - 10, float(layout.pictureHeight) - 10),
        ImGuiCond_Always, ImVec2(1, 1));
    ImGui::Begin("Legend", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                     ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing |
                     ImGuiWindowFlags_NoNav | ImGuiWindowFlags_NoInputs);
    ImGui::TextUnformatted(label.c_str());
    ImDrawList* dl = ImGui::GetWindowDrawList();
    const float margin = 24, w = 220, h = 14, tick = 4;  // margin: room for half an end label
    const ImVec2 p0(ImGui::GetCursorScreenPos().x + margin, ImGui::GetCursorScreenPos().y);
    const int n = 64;
    for (int i = 0; i < n; ++i) {
        const auto col = map.at((double(i) + 0.5) / n);
        dl->AddRectFilled(ImVec2(p0.x + w * float(i) / n, p0.y),
                          ImVec2(p0.x + w * float(i + 1) / n + 1, p0.y + h),
                          IM_COL32(int(col[0] * 255), int(col[1] * 255), int(col[2] * 255), 255));
    }
    std::vector<double> ticks = legendTicks(range[0], range[1], 5);
    ticks.insert(ticks.begin(), range[0]), ticks.push_back(range[1]);
    float lastEnd = -1e9f;
    for (std::size_t i = 0; i < ticks.size(); ++i) {
        char text[32];
        std::snprintf(text, sizeof text, "%.4g", std::abs(ticks[i]) < 1e-12 ? 0.0 : ticks[i]);
        const float x =
            p0.x +
            w * float(range[1] > range[0] ? (ticks[i] - range[0]) / (range[1] - range[0]) : 0.0);
        const float tw = ImGui::CalcTextSize(text).x;
        const bool end = i == 0 || i + 1 == ticks.size();
        // Inner ticks that would crowd a neighbour or the last end are left out.
        if (!end && (x - tw / 2 < lastEnd + 6 ||
                     x + tw / 2 > p0.x + w - ImGui::CalcTextSize("0.0000").x / 2 - 6))
            continue;
        dl->AddLine(ImVec2(x, p0.y + h), ImVec2(x, p0.y + h + tick), IM_COL32(230, 230, 230, 255));
        dl->AddText(ImVec2(x - tw / 2, p0.y + h + tick + 1), IM_COL32(230, 230, 230, 255), text);
        lastEnd = x + tw / 2;
    }
    ImGui::Dummy(ImVec2(w + 2 * margin, h + tick + ImGui::GetTextLineHeight() + 2));
    ImGui::End();
}

PanelActions keyboardActions(const std::vector<KeyPress>& presses, ViewerUi& ui, Scene& scene) {
    PanelActions act;
    for (const KeyPress& k : presses) {
        const bool shift = (k.mods & GLFW_MOD_SHIFT) != 0;
        switch (k.key) {
            case GLFW_KEY_SPACE:
                act.togglePlay = !act.togglePlay;
                break;
            case GLFW_KEY_RIGHT:
                act.stepBy += shift ? 10 : 1;
                break;
            case GLFW_KEY_LEFT:
                act.stepBy -= shift ? 10 : 1;
                break;
            case GLFW_KEY_HOME:
                act.jumpToLast = false;
                break;
            case GLFW_KEY_END:
                act.jumpToLast = true;
                break;
            case GLFW_KEY_R:
                act.resetCamera = true;
                break;
            case GLFW_KEY_X:
                act.view = shift ? ViewDirection::MinusX : ViewDirection::PlusX;
                break;
            case GLFW_KEY_Y:
                act.view = shift ? ViewDirection::MinusY : ViewDirection::PlusY;
                break;
            case GLFW_KEY_Z:
                act.view = shift ? ViewDirection::MinusZ : ViewDirection::PlusZ;
                break;
            case GLFW_KEY_I:
                act.view = ViewDirection::Iso;
                break;
            case GLFW_KEY_T:
                scene.overlays.timeLabel = !scene.overlays.timeLabel;
                break;
            case GLFW_KEY_A:
                scene.overlays.axes = !scene.overlays.axes;
                break;
            case GLFW_KEY_B:
                scene.overlays.outline = !scene.overlays.outline;
                break;
            case GLFW_KEY_S:
                act.screenshot = true;
                break;
            case GLFW_KEY_H:
            case GLFW_KEY_F1:
                ui.help = !ui.help;
                break;
            case GLFW_KEY_ESCAPE:
                ui.help = false;
                break;
            case GLFW_KEY_Q:
                act.quit = true;
                break;
            default:
                break;
        }
    }
    return act;
}

void helpPanel(ViewerUi& ui, const ViewerLayout& layout) {
    if (!ui.help) return;
    static const char* const keys[][2] = {
        {"space", "play / pause"},
        {"left, right", "one step back, forward (shift: 10)"},
        {"home, end", "first, last step"},
        {"left drag", "orbit"},
        {"right drag", "pan"},
        {"wheel", "zoom"},
        {"r", "reset the camera (fit the data)"},
        {"x, y, z", "look along +x, +y, +z (shift: -x, -y, -z)"},
        {"i", "isometric view"},
        {"t, a, b", "time label, axes triad, outline box"},
        {"s", "screenshot"},
        {"h, F1", "this help (esc closes it)"},
        {"q", "quit"},
    };
    ImGui::SetNextWindowPos(ImVec2(float(layout.pictureX) + 0.5f * float(layout.pictureWidth),
                                   0.5f * float(layout.pictureHeight)),
                            ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    ImGui::Begin("Keyboard shortcuts", &ui.help,
                 ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse |
                     ImGuiWindowFlags_NoSavedSettings);
    if (ImGui::BeginTable("keys", 2)) {
        for (const auto& k : keys) {
            ImGui::TableNextRow();
            ImGui::TableNextColumn(), ImGui::TextUnformatted(k[0]);
            ImGui::TableNextColumn(), ImGui::TextUnformatted(k[1]);
        }
        ImGui::EndTable();
    }
    ImGui::End();
}

}  // namespace plume::render
