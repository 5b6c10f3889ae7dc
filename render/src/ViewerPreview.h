// SPDX-License-Identifier: MIT
// The viewer's preview (issue 16): while the step under the playhead waits for its exact bake,
// its preview (cache/Preview.h: a subsample at a coarser voxel, cached on disk), made off the
// render thread by a provider, is shown and marked as such until the exact step replaces it.
// One preview at a time; a step whose exact bake is on disk gets none (the provider says so).
// Private to render/.
#pragma once
#include <cstddef>
#include <cstdint>
#include <future>
#include <memory>
#include <optional>
#include <string>

#include "plume/render/Viewer.h"

namespace plume::render {

class ViewerPreview {
  public:
    explicit ViewerPreview(PreviewProvider provider) : mProvider(std::move(provider)) {}
    ~ViewerPreview();
    ViewerPreview(const ViewerPreview&) = delete;
    ViewerPreview& operator=(const ViewerPreview&) = delete;

    /// Once per frame, never blocking: the preview of `step` when `waiting` (the playhead waits
    /// on its exact bake) and it is made; starts making it when none is on its way. Null
    /// otherwise (also when the provider had none or failed: said once in error()).
    std::shared_ptr<const cache::BakedStep> update(std::size_t step, bool waiting);
    /// Whether `step`'s preview is made, or known to be none (always, without a provider).
    bool resolved(std::size_t step) const noexcept { return !mProvider || mDoneStep == step; }
    /// Why the last preview could not be made ("" none; also said on stderr).
    const std::string& error() const noexcept { return mError; }

  private:
    PreviewProvider mProvider;
    std::future<std::optional<cache::BakedStep>> mPending;
    std::size_t mPendingStep = SIZE_MAX;
    std::size_t mDoneStep = SIZE_MAX;  // the step of mReady, or one that has no preview
    std::shared_ptr<const cache::BakedStep> mReady;
    std::string mError;
};

}  // namespace plume::render
