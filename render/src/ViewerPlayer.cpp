// SPDX-License-Identifier: MIT
#include "ViewerPlayer.h"

#include <imgui.h>

#include <algorithm>

namespace plume::render {

namespace {

using Clock = std::chrono::steady_clock;

ImU32 stateColour(cache::StepState s) {
    switch (s) {
        case cache::StepState::Ready:
            return IM_COL32(70, 180, 90, 255);
        case cache::StepState::Baking:
            return IM_COL32(230, 160, 40, 255);
        case cache::StepState::Loading:
            return IM_COL32(90, 150, 230, 255);
        case cache::StepState::Queued:
            return IM_COL32(150, 150, 170, 255);
        case cache::StepState::Failed:
            return IM_COL32(220, 50, 50, 255);
        case cache::StepState::Absent:
            break;
    }
    return IM_COL32(60, 60, 60, 255);
}

}  // namespace

ViewerPlayer::ViewerPlayer(const cache::Playback& initial, bool play,
                           cache::DensityReference& reference, std::optional<std::size_t> start)
    : mReference(reference),
      mCurrent(start && *start >= initial.order.first && *start <= initial.order.last
                   ? *start
                   : initial.order.first),
      mDirection(initial.direction),
      mPlaying(play),
      mLoop(initial.order.loop),
      mPingPong(initial.order.pingPong),
      mSpeed(float(initial.stepsPerSecond > 0 ? initial.stepsPerSecond : 10.0)),
      mLastAdvance(Clock::now()) {
    mReference.setPlaying(mPlaying);
}

cache::StepView ViewerPlayer::advance(cache::StepCache& steps) {
    cache::StepView view = steps.request(mCurrent);
    if (!mPlaying || view.state == cache::StepView::State::Pending ||
        std::chrono::duration<double>(Clock::now() - mLastAdvance).count() <
            1.0 / std::max(mSpeed, 0.1f))
        return view;
    int d = mDirection;
    if (const auto next = steps.playback().order.next(mCurrent, d)) {
        mCurrent = *next, mDirection = d;
        view = steps.request(mCurrent);
    } else {
        mPlaying = false;
        mReference.setPlaying(false);
    }
    mLastAdvance = Clock::now();
    return view;
}

void ViewerPlayer::togglePlay() {
    mPlaying = !mPlaying;
    mReference.setPlaying(mPlaying);
    mLastAdvance = Clock::now();
}

void ViewerPlayer::stepBy(long delta, const cache::StepCache& steps) {
    const cache::PlayOrder order = steps.playback().order;
    if (mPlaying) togglePlay();
    const long to = std::clamp(long(mCurrent) + delta, long(order.first), long(order.last));
    mCurrent = std::size_t(to);
}

void ViewerPlayer::jumpToEnd(bool last, const cache::StepCache& steps) {
    const cache::PlayOrder order = steps.playback().order;
    if (mPlaying) togglePlay();
    mCurrent = last ? order.last : order.first;
}

void ViewerPlayer::apply(cache::StepCache& steps) const {
    cache::Playback p = steps.playback();
    p.order.loop = mLoop, p.order.pingPong = mPingPong;
    p.direction = mDirection;
    p.stepsPerSecond = mSpeed;
    steps.setPlayback(p);
}

void ViewerPlayer::timeline(cache::StepCache& steps) {
    if (ImGui::Button(mPlaying ? "pause" : "play", ImVec2(60, 0))) togglePlay();
    ImGui::SameLine();
    bool changed = false;
    if (ImGui::Button(mDirection > 0 ? "forward" : "backward", ImVec2(80, 0)))
        mDirection = -mDirection, changed = true;
    ImGui::SameLine();
    changed |= ImGui::Checkbox("loop", &mLoop);
    ImGui::SameLine();
    changed |= ImGui::Checkbox("ping-pong", &mPingPong);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(150);
    changed |= ImGui::SliderFloat("steps/s", &mSpeed, 0.5f, 60.0f, "%.1f");
    if (changed) apply(steps);
    const cache::PlayOrder order = steps.playback().order;
    int scrub = int(mCurrent);
    ImGui::SetNextItemWidth(-1);
    if (ImGui::SliderInt("##step", &scrub, int(order.first), int(order.last)))
        mCurrent = std::size_t(scrub);
    // One cell per step: absent, queued, loading, baking, ready, failed.
    ImDrawList* dl = ImGui::GetWindowDrawList();
    const ImVec2 p0 = ImGui::GetCursorScreenPos();
    const float w = ImGui::GetContentRegionAvail().x, cell = w / float(order.size());
    for (std::size_t s = order.first; s <= order.last; ++s) {
        const float x0 = p0.x + cell * float(s - order.first);
        dl->AddRectFilled(ImVec2(x0, p0.y), ImVec2(x0 + std::max(cell - 1, 1.0f), p0.y + 10),
                          stateColour(steps.state(s)));
    }
    ImGui::Dummy(ImVec2(w, 12));
}

std::string stepStateText(const cache::StepView& view, std::size_t current) {
    const std::string step = "step " + std::to_string(current);
    switch (view.state) {
        case cache::StepView::State::Ready:
            return step;
        case cache::StepView::State::Failed:
            return step + " failed: " + view.error;
        case cache::StepView::State::Pending:
            break;
    }
    return step + (view.data ? " pending, showing " + std::to_string(view.shown) : " pending");
}

}  // namespace plume::render
