// SPDX-License-Identifier: MIT
#include "ViewerQuery.h"

#include <imgui.h>

#include <chrono>
#include <cstdio>

namespace plume::render {

ViewerQuery::ViewerQuery(QueryProvider provider, const std::string& initial)
    : mProvider(std::move(provider)), mActive(mProvider ? initial : std::string()) {
    if (!mActive.empty()) std::snprintf(mText, sizeof mText, "%s", mActive.c_str());
}

ViewerQuery::~ViewerQuery() {
    if (mPending.valid())
        mPending.wait();  // the provider holds references into the viewer's caller
}

void ViewerQuery::start(std::size_t step) {
    if (!mProvider || mActive.empty() || mPending.valid()) return;
    mPendingStep = step;
    mPending = std::async(std::launch::async, [provider = mProvider, step, text = mActive] {
        return provider(step, text);
    });
}

void ViewerQuery::update(const cache::BakedStep* shown, FrameRenderer& renderer) {
    if (mPending.valid() &&
        mPending.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
        try {
            mResult = mPending.get();
            mError.clear();
        } catch (const std::exception& e) {
            mResult.reset();
            mError = e.what();
            mActive.clear();  // a bad query is not retried every step
        }
        mHighlightSent = false;
    }
    const std::size_t step =
        shown && shown->meta.step >= 0 ? std::size_t(shown->meta.step) : SIZE_MAX;
    if (step != mShownStep) {  // a new step was uploaded: its highlight was cleared
        mShownStep = step;
        mHighlightSent = false;
        if (step != SIZE_MAX && !mActive.empty() && (!mResult || mResult->step != step))
            start(step);
    }
    if (!mHighlightSent && shown && shown->particles) {
        const bool fits =
            mResult && mResult->step == step && mResult->mask.size() == shown->particles->count;
        renderer.setHighlight(fits ? std::span<const std::uint8_t>(mResult->mask)
                                   : std::span<const std::uint8_t>());
        mHighlightSent = true;
    }
}

void ViewerQuery::panel() {
    if (!mProvider) {
        ImGui::TextUnformatted("(not offered for this source)");
        return;
    }
    const bool enter =
        ImGui::InputText("query", mText, sizeof mText, ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::SameLine();
    if ((ImGui::Button("find") || enter) && mShownStep != SIZE_MAX) {
        mActive = mText;
        mResult.reset();
        mHighlightSent = false;
        start(mShownStep);
    }
    ImGui::SameLine();
    if (ImGui::Button("clear"))
        mActive.clear(), mResult.reset(), mError.clear(), mHighlightSent = false;
    ImGui::PushStyleColor(ImGuiCol_Text,
                          ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));  // wrapped, never cut
    ImGui::TextWrapped("speed > 5, nonfinite, top 10 by density, id == 42 or nan(x)");
    ImGui::PopStyleColor();
    if (mPending.valid()) ImGui::Text("searching step %zu ...", mPendingStep);
    if (!mError.empty()) {  // wrapped: a parse error names the query and where it went wrong (issue
                            // 19: it was cut)
        ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.35f, 0.3f, 1));
        ImGui::TextWrapped("%s", mError.c_str());
        ImGui::PopStyleColor();
    }
    if (!mResult) return;
    ImGui::Text("step %zu: %zu of %zu particles match%s", mResult->step, mResult->matches,
                mResult->particles,
                mResult->droppedMatches ? (", " + std::to_string(mResult->droppedMatches) +
                                           " dropped at read (NaN/Inf position)")
                                              .c_str()
                                        : "");
    ImGui::BeginChild("matches", ImVec2(0, 160), true, ImGuiWindowFlags_HorizontalScrollbar);
    for (const std::string& row : mResult->rows) ImGui::TextUnformatted(row.c_str());
    ImGui::EndChild();
}

}  // namespace plume::render
