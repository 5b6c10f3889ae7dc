// SPDX-License-Identifier: MIT
// The viewer's trajectory arrows: the shown step's arrows with the scene's parameters, from the
// streaming cache's product when it matches, else computed off the render thread (the window
// never waits), drawn as a geometry pass; and their panel (on/off, window, thresholds, style,
// counts). Needs the viewer's GL context.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <future>
#include <optional>
#include <string>

#include "plume/cache/BakedStep.h"
#include "plume/render/ArrowRenderer.h"
#include "plume/render/Scene.h"

namespace plume::render {

using ArrowProvider =
    std::function<cache::TrajectoryArrows(std::size_t step, const cache::ArrowParams&)>;

class ViewerArrows {
  public:
    /// `provider` may be empty (no arrows offered); `radius` is the kernel radius the defaults
    /// derive from.
    ViewerArrows(ArrowProvider provider, double radius);
    ~ViewerArrows();

    /// Once per frame: follows the shown step and the scene's parameters. Never blocks.
    void update(const Scene& scene, const cache::BakedStep* shown);
    /// The geometry pass (with the frame's view).
    void draw(const Scene& scene, const ViewSetup& view);
    /// The panel's widgets (inside an open ImGui window).
    void panel(Scene& scene);
    /// Counts the arrow sets shown (the picture changes without the scene when one arrives).
    std::uint64_t revision() const noexcept { return mRevision; }

  private:
    struct Key {
        std::size_t step = 0;
        cache::ArrowParams params;
        bool operator==(const Key&) const = default;
    };
    void show(const Key& key, const cache::TrajectoryArrows& arrows);

    ArrowProvider mProvider;
    double mRadius;
    ArrowRenderer mGl;
    std::optional<Key> mShown, mPendingKey;
    std::future<cache::TrajectoryArrows> mPending;
    cache::TrajectoryArrows mCounts;  // of the shown arrows (positions dropped)
    std::string mError;
    std::atomic<double> mSeconds{0};
    std::uint64_t mRevision = 0;
};

}  // namespace plume::render
