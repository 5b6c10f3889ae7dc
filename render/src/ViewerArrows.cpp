// SPDX-License-Identifier: MIT
#include "ViewerArrows.h"

#include <imgui.h>

#include <chrono>

namespace plume::render {

ViewerArrows::ViewerArrows(ArrowProvider provider, double radius)
    : mProvider(std::move(provider)), mRadius(radius) {}

ViewerArrows::~ViewerArrows() {
    if (mPending.valid())
        mPending.wait();  // the provider holds references into the viewer's caller
}

void ViewerArrows::show(const Key& key, const cache::TrajectoryArrows& arrows) {
    mGl.upload(arrows);
    ++mRevision;
    mShown = key;
    mCounts = arrows;
    mCounts.xyz.clear(), mCounts.members.clear();
    mCounts.members.resize(arrows.count());  // count() for the panel
    mError.clear();
}

void ViewerArrows::update(const Scene& scene, const cache::BakedStep* shown) {
    if (mPending.valid() &&
        mPending.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
        try {
            const cache::TrajectoryArrows a = mPending.get();
            show(*mPendingKey, a);
        } catch (const std::exception& e) {
            mError = e.what();
            mShown = mPendingKey;  // do not retry the same request every frame
        }
        mPendingKey.reset();
    }
    if (!scene.arrows.enabled || !shown || !mProvider || shown->meta.step < 0) return;
    const Key want{std::size_t(shown->meta.step), arrowParams(scene.arrows, mRadius)};
    if (mShown && *mShown == want) return;
    if (shown->arrows && shown->arrows->params == want.params) {  // prefetched with the step
        show(want, *shown->arrows);
        return;
    }
    if (mPending.valid()) return;  // one request at a time; the newest wish is asked next
    mPendingKey = want;
    mPending = std::async(std::launch::async, [provider = mProvider, want, this] {
        const auto t0 = std::chrono::steady_clock::now();
        cache::TrajectoryArrows a = provider(want.step, want.params);
        mSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return a;
    });
}

void ViewerArrows::draw(const Scene& scene, const ViewSetup& view) {
    if (!scene.arrows.enabled || !mShown || mGl.arrows() == 0) return;
    mGl.draw(view, arrowStyle(scene.arrows, mRadius));
}

void ViewerArrows::panel(Scene& scene) {
    ArrowSettings& a = scene.arrows;
    if (!mProvider) {
        ImGui::TextUnformatted("(not offered for this source)");
        return;
    }
    ImGui::Checkbox("arrows", &a.enabled);
    const cache::ArrowParams p = arrowParams(a, mRadius);
    int window = int(a.window);
    if (ImGui::SliderInt("window (steps)", &window, 2, 8)) a.window = std::size_t(window);
    float threshold = float(p.threshold), minLength = float(p.minLength),
          width = float(arrowWidth(a, mRadius));
    const float r = float(mRadius);
    if (ImGui::SliderFloat("threshold (length^2)", &threshold, 1e-4f * r * r, 16.0f * r * r, "%.3g",
                           ImGuiSliderFlags_Logarithmic))
        a.threshold = threshold;
    if (ImGui::SliderFloat("min length", &minLength, 0.0f, 4.0f * r, "%.3g"))
        a.minLength = minLength;
    int minCluster = int(a.minClusterSize);
    if (ImGui::SliderInt("min cluster size", &minCluster, 1, 200, "%d",
                         ImGuiSliderFlags_Logarithmic))
        a.minClusterSize = std::size_t(std::max(minCluster, 1));
    if (ImGui::SliderFloat("width", &width, 0.02f * r, 2.0f * r, "%.3g",
                           ImGuiSliderFlags_Logarithmic))
        a.width = width;
    float head = float(a.headSize);
    if (ImGui::SliderFloat("head size", &head, 1.0f, 8.0f, "%.1f")) a.headSize = head;
    float colour[3] = {float(a.colour[0]), float(a.colour[1]), float(a.colour[2])};
    if (ImGui::ColorEdit3("arrow colour", colour)) a.colour = {colour[0], colour[1], colour[2]};
    if (ImGui::Button("defaults from the kernel radius"))
        a.threshold.reset(), a.minLength.reset(), a.width.reset();
    if (!a.enabled) return;
    if (!mError.empty()) ImGui::TextWrapped("arrows failed: %s", mError.c_str());
    if (mShown)
        ImGui::Text(
            "step %zu: %zu pathlines (%zu missing), %zu too short\n%zu clusters: %zu kept, %zu "
            "dropped (%zu pathlines)",
            mShown->step, mCounts.pathlines, mCounts.missing, mCounts.tooShort, mCounts.clusters,
            mCounts.count(), mCounts.droppedClusters, mCounts.inDroppedClusters);
    if (mPending.valid())
        ImGui::TextUnformatted("computing arrows...");
    else if (mSeconds > 0)
        ImGui::Text("last computed in %.0f ms", 1e3 * mSeconds);
}

}  // namespace plume::render
