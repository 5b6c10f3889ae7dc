// SPDX-License-Identifier: MIT
// The viewer's picture under the panels: the scene at the render scale, blitted to the window;
// the papers' points | spheres comparison side by side. Private to render/.
#pragma once
#include <cstdint>
#include <string>

#include "plume/render/FrameRenderer.h"
#include "plume/render/Scene.h"

namespace plume::render {

struct DrawRequest {
    int x = 0, y = 0, width = 0,
        height = 0;  ///< the window's area for the picture (GL pixels, bottom-left origin)
    float renderScale = 1;
    bool compare = false;  ///< points left, spheres right (particle modes)
    bool hasStep = false;  ///< false: only the background
    double densityReference = 0;
};

/// Clears the window's framebuffer to the background and draws the picture into it. Returns
/// the seconds it took to submit.
double drawPicture(FrameRenderer& renderer, const Scene& scene, const DrawRequest& r, int fbw,
                   int fbh);

/// What a picture depends on: the scene as drawn (its JSON), the request and the renderer's and
/// the arrows' revisions. "" for what cannot be shown again (the side-by-side comparison, whose
/// halves are two draws, or no step).
std::string pictureKey(const Scene& scene, const DrawRequest& r, std::uint64_t revision);

/// The viewer's last picture (issue 20): a frame whose key equals it shows the renderer's last
/// frame again (a blit) instead of drawing an unchanged still picture.
class PictureMemo {
  public:
    /// Whether a frame with `key` must be drawn (then it becomes the last picture).
    bool mustDraw(const std::string& key);
    /// The renderer drew something else (a screenshot): the next frame is drawn.
    void forget() { mKey.clear(); }
    std::size_t drawn() const noexcept { return mDrawn; }
    std::size_t reused() const noexcept { return mReused; }

  private:
    std::string mKey;
    std::size_t mDrawn = 0, mReused = 0;
};

/// drawPicture(), or the last picture blitted again when `memo` says it is unchanged. Returns the
/// seconds drawing took (0 when shown again).
double drawOrReuse(FrameRenderer& renderer, const Scene& scene, const DrawRequest& r, int fbw,
                   int fbh, const std::string& key, PictureMemo& memo);

}  // namespace plume::render
