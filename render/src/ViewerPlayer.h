// SPDX-License-Identifier: MIT
// The viewer's playhead: which step the window shows, moved at the target rate once the step it
// is on is ready (the window never waits for a bake), and the timeline panel's widgets (play,
// direction, loop, ping-pong, rate, the scrubber and one cell per step). Private to render/.
#pragma once
#include <chrono>
#include <cstddef>
#include <optional>
#include <string>

#include "plume/cache/DensityReference.h"
#include "plume/cache/StepCache.h"

namespace plume::render {

class ViewerPlayer {
  public:
    /// Starts at `start` when it lies in the range, else at the range's first step.
    ViewerPlayer(const cache::Playback& initial, bool play, cache::DensityReference& reference,
                 std::optional<std::size_t> start = std::nullopt);

    /// Requests the playhead's step and moves the playhead on when it is due and the step is
    /// not pending; returns what to show this frame.
    cache::StepView advance(cache::StepCache& steps);
    void togglePlay();
    /// Pauses and moves the playhead by `delta` steps inside the range (keyboard arrows).
    void stepBy(long delta, const cache::StepCache& steps);
    /// Pauses and puts the playhead on the range's first (false) or last (true) step.
    void jumpToEnd(bool last, const cache::StepCache& steps);
    std::size_t current() const noexcept { return mCurrent; }
    bool playing() const noexcept { return mPlaying; }

    /// The timeline's widgets (inside an open ImGui window): buttons, the scrubber, the cells.
    void timeline(cache::StepCache& steps);

  private:
    void apply(cache::StepCache& steps) const;

    cache::DensityReference& mReference;
    std::size_t mCurrent = 0;
    int mDirection = 1;
    bool mPlaying = false, mLoop = true, mPingPong = false;
    float mSpeed = 10;
    std::chrono::steady_clock::time_point mLastAdvance;
};

/// "step 12 pending, showing 11" and the like: what the status line says of `view`.
std::string stepStateText(const cache::StepView& view, std::size_t current);

}  // namespace plume::render
