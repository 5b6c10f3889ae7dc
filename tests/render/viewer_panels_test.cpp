// SPDX-License-Identifier: MIT
// The viewer's side bar driven through ImGui's own state, without a window (Debian's ImGui has
// no test engine): the ambient-occlusion box can be ticked (it shared its section header's ID,
// issue 19), and the layout keeps the panels apart at 1280x800.
#include <gtest/gtest.h>

#include <imgui.h>
#include <imgui_internal.h>

#include "../cache/SyntheticSource.h"
#include "RenderTestSupport.h"
#include "ViewerArrows.h"
#include "ViewerPanels.h"
#include "ViewerQuery.h"
#include "plume/render/FrameRenderer.h"
#include "plume/render/Headless.h"

using namespace plume;
using namespace plume::render;

namespace {

const bool kPinnedToLlvmpipe = test::pinLlvmpipe();

/// A headless ImGui context of `w` x `h` with its font atlas built.
struct HeadlessImGui {
    HeadlessImGui(int w, int h) {
        ImGui::CreateContext();
        ImGuiIO& io = ImGui::GetIO();
        io.DisplaySize = ImVec2(float(w), float(h));
        io.DeltaTime = 1.0f / 60.0f;
        io.IniFilename = nullptr;
        unsigned char* pixels = nullptr;
        int fw = 0, fh = 0;
        io.Fonts->GetTexDataAsRGBA32(&pixels, &fw, &fh);
    }
    ~HeadlessImGui() { ImGui::DestroyContext(); }
};

struct SideBarRig {
    HeadlessRenderer gpu;
    test::SyntheticSource source{4};
    cache::StepCache steps{source, {}};
    cache::DensityReference reference;
    ViewerOptions options;
    Scene scene;
    ViewerUi ui;
    ViewerArrows arrows{{}, 1.0};
    ViewerQuery query{{}, ""};
    ViewerLayout layout = viewerLayout(1280, 800);

    /// One frame with the mouse at (x, y), its left button `down`.
    PanelActions frame(float x, float y, bool down) {
        ImGuiIO& io = ImGui::GetIO();
        io.MousePos = ImVec2(x, y);
        io.MouseDown[0] = down;
        ImGui::NewFrame();
        PanelContext c{scene, ui, gpu.frame(), arrows, query, reference, options};
        const PanelActions a = sideBar(c, steps, layout);
        ImGui::EndFrame();
        return a;
    }
};

}  // namespace

TEST(ViewerPanels, TheAmbientOcclusionBoxCanBeTicked) {
    HeadlessImGui imgui(1280, 800);
    SideBarRig rig;
    rig.frame(-1, -1, false);
    // Open the section as a click on its header would (its state lives in the window's storage).
    ImGuiWindow* bar = ImGui::FindWindowByName("Plume");
    ASSERT_NE(bar, nullptr);
    const ImGuiID header = bar->GetID("Ambient occlusion"), box = bar->GetID("compute and show AO");
    ASSERT_NE(header, box);
    bar->StateStorage.SetInt(header, 1);
    // Find the box by hovering down the side bar, then click it.
    float found = -1;
    for (float y = 0; y < float(rig.layout.pictureHeight) && found < 0; y += 2) {
        rig.frame(20, y, false);
        rig.frame(20, y, false);
        if (ImGui::GetCurrentContext()->HoveredIdPreviousFrame == box) found = y;
    }
    ASSERT_GE(found, 0) << "the AO checkbox is not in the side bar";
    EXPECT_FALSE(rig.scene.ambientOcclusion.enabled);
    rig.frame(20, found, true);
    rig.frame(20, found, false);
    EXPECT_TRUE(rig.scene.ambientOcclusion.enabled);
    EXPECT_EQ(bar->StateStorage.GetInt(header, 0), 1) << "the click reached the section header";
}

TEST(ViewerPanels, TheLayoutKeepsPanelsApartAndThePictureFree) {
    for (const auto& [w, h] :
         {std::pair(1280, 800), std::pair(1920, 1080), std::pair(2560, 1440)}) {
        const ViewerLayout l = viewerLayout(w, h);
        EXPECT_GE(l.sideWidth, 300.0f) << w;
        EXPECT_EQ(l.pictureX, int(l.sideWidth)) << w;  // right of the side bar
        EXPECT_EQ(l.pictureY, 0);
        EXPECT_EQ(l.pictureX + l.pictureWidth, w);
        EXPECT_EQ(l.pictureHeight + int(l.timelineHeight), h);  // above the timeline
        EXPECT_GT(l.pictureWidth, w / 2);
    }
}

TEST(ViewerPanels, TheNormalisationLineNamesWhatThePictureIsDividedBy) {
    cache::DensityReference r;
    // A preview before any exact step: its own maximum, not the reference's 1.
    EXPECT_EQ(normalisationLine(r, 3.25), "normalisation 3.25 (the preview's own maximum)");
    EXPECT_EQ(normalisationLine(r, std::nullopt), "normalisation 1 (none)");
    r.setAllSteps(42.0);
    EXPECT_EQ(normalisationLine(r, std::nullopt), "normalisation 42 (all steps)");
}
