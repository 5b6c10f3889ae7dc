// SPDX-License-Identifier: MIT
// The viewer's picture under the panels: the scene at the render scale, blitted to the window;
// the papers' points | spheres comparison side by side. Private to render/.
#pragma once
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

}  // namespace plume::render
