// SPDX-License-Identifier: MIT
// The viewer's panels: the scene (volume look, particles, arrows, ambient occlusion, the query
// box, normalisation, screenshot and save buttons), the cache's report and the colour legend.
// Panels edit the scene and the viewer's own settings, and report what the user asked for
// (PanelActions); they never write files or move the camera themselves. Private to render/.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "ViewerArrows.h"
#include "ViewerQuery.h"
#include "ViewerWindow.h"
#include "plume/cache/DensityReference.h"
#include "plume/cache/StepCache.h"
#include "plume/render/FrameRenderer.h"
#include "plume/render/Framing.h"
#include "plume/render/Scene.h"
#include "plume/render/Viewer.h"

namespace plume::render {

/// Where everything goes in a window (issue 19: nothing overlaps at 1280x800 and up): a side bar
/// on the left, the timeline along the bottom, the picture in the rest. Window pixels, y down.
struct ViewerLayout {
    float sideWidth = 0, timelineHeight = 0;
    int pictureX = 0, pictureY = 0, pictureWidth = 1, pictureHeight = 1;
};
ViewerLayout viewerLayout(int width, int height);

/// What the viewer shows beside the scene (not in scene files).
struct ViewerUi {
    float renderScale = 0.5f;
    bool compare = false;  ///< points | spheres side by side
    int aoSamples =
        16;  ///< the slider's value, applied on release (each value is another AO product)
    int colourIndex = 0;  ///< into colourMaps()
    std::string status;   ///< what the last button did
    bool statusFailed = false;
    std::vector<std::string> cacheWarnings;  ///< the latest few (all go to stderr)
    std::string gpuWarning;  ///< the step shown exceeds the GPU budget alone ("" it fits)
    double frameMs = 0, renderMs = 0;
    bool help = false;  ///< the keyboard shortcuts panel
};

/// What the user asked for this frame, by a button or a key.
struct PanelActions {
    bool screenshot = false, saveScene = false, resetCamera = false, togglePlay = false,
         quit = false;
    std::optional<ViewDirection> view;
    long stepBy = 0;                 ///< arrow keys
    std::optional<bool> jumpToLast;  ///< Home (false), End (true)
};
/// The keyboard shortcuts of `presses` (GLFW key codes and modifier bits, ImGuiSession's queue),
/// listed by helpPanel.
PanelActions keyboardActions(const std::vector<KeyPress>& presses, ViewerUi& ui, Scene& scene);
/// The shortcuts, centred over the picture, while ui.help.
void helpPanel(ViewerUi& ui, const ViewerLayout& layout);

/// Everything the panels read or edit.
struct PanelContext {
    Scene& scene;
    ViewerUi& ui;
    FrameRenderer& renderer;
    ViewerArrows& arrows;
    ViewerQuery& query;
    cache::DensityReference& reference;
    const ViewerOptions& options;
    /// A preview shown before any exact step is normalised by its own maximum (this), not by
    /// `reference`; nullopt otherwise.
    std::optional<double> previewReference = std::nullopt;
};

/// The volume section's line: what the picture's density is divided by and where it comes from.
std::string normalisationLine(const cache::DensityReference& reference,
                              std::optional<double> previewReference);

/// The side bar: buttons, then the view, volume, particles, arrows, AO, query and cache sections.
PanelActions sideBar(PanelContext& c, cache::StepCache& steps, const ViewerLayout& layout);
/// "GPU: 3 steps resident, 21.9 MiB of 512.00 MiB, uploads 3 (mean 1.2 ms), 9 shown without
/// upload, 0 evictions": the cache panel's line and the one the viewer prints on leaving after
/// --frames.
std::string gpuResidencyLine(const GpuResidency& g);
/// What the panel and stderr say when the volume of `step` alone exceeds the GPU budget.
std::string gpuOverBudgetText(std::size_t step, const GpuResidency& g);

/// The colour legend of the particle modes, anchored to the picture's bottom right (nothing in
/// volume mode or without a colour). `label` names what the colours show.
void legendWindow(const Scene& scene, FrameRenderer& renderer, const std::string& label,
                  const ViewerLayout& layout);

}  // namespace plume::render
