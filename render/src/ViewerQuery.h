// SPDX-License-Identifier: MIT
// The viewer's query box (issue 8, "finding the particle that went wrong"): a query over the
// shown step's attributes (ingest/Query.h), run off the render thread by a provider that reads
// the step from the file; the matches listed with all their attributes, and highlighted in the
// particle modes (FrameRenderer::setHighlight). Needs the viewer's ImGui context.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <future>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "plume/cache/BakedStep.h"
#include "plume/render/FrameRenderer.h"
#include "plume/render/Viewer.h"

namespace plume::render {

/// Runs `query` on step `step` (throws plume::Error / QueryError with a clear message).
using QueryProvider = std::function<QueryMatches(std::size_t step, const std::string& query)>;

class ViewerQuery {
  public:
    /// `initial`: a query run on the first step shown ("": none).
    ViewerQuery(QueryProvider provider, const std::string& initial);
    bool startsOpen() const noexcept { return !mActive.empty(); }
    ~ViewerQuery();

    /// Once per frame: collects a finished query, re-runs the query when the shown step changes,
    /// and keeps the renderer's highlight in step with it. Never blocks.
    void update(const cache::BakedStep* shown, FrameRenderer& renderer);
    /// The panel's widgets (inside an open ImGui window).
    void panel();

  private:
    void start(std::size_t step);

    QueryProvider mProvider;
    char mText[256] = "nonfinite";
    std::string mActive;  // the query the results are for ("" none)
    std::optional<QueryMatches> mResult;
    std::future<QueryMatches> mPending;
    std::size_t mPendingStep = 0, mShownStep = SIZE_MAX;
    bool mHighlightSent = false;
    std::string mError;
};

}  // namespace plume::render
