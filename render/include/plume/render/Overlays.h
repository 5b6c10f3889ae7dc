// SPDX-License-Identifier: MIT
// What a picture shows besides the data (issue 19, ParaView's basics): the time label, the axes
// triad in the bottom-left corner and the outline of the framed box. One geometry in picture
// pixels for both places that draw it: the viewer (ImGui's draw list) and `plume render` (into
// the PNG, drawOverlays). GL-free.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "plume/render/Image.h"
#include "plume/render/Scene.h"
#include "plume/render/VolumeRenderer.h"

namespace plume::render {

struct OverlayLine {
    double x0, y0, x1, y1;  ///< picture pixels, y down
    std::array<std::uint8_t, 3> colour;
};
struct OverlayText {
    double x, y;  ///< top left, picture pixels
    std::string text;
    std::array<std::uint8_t, 3> colour;
};
struct OverlayPicture {
    std::vector<OverlayLine> lines;
    std::vector<OverlayText> texts;
};

/// "t = 12.5   step 3 of 0..59"
std::string timeLabel(double time, std::size_t step, std::size_t first, std::size_t last);

/// The scene's overlays (scene.overlays) for a `width` x `height` picture seen through `view`:
/// the outline of the framed box (camera.frame, else [lo, hi]; frame-relative like the view),
/// the triad (x red, y green, z blue, `scale` sized) and `label` top left (when the time label
/// is on). Lines behind the eye are left out.
OverlayPicture overlayGeometry(const Scene& scene, const ViewSetup& view, const double lo[3],
                               const double hi[3], const double frameOrigin[3], int width,
                               int height, const std::string& label, int scale);

/// The line width and text scale of a picture this size: its shorter side / 300, at least 1 (the
/// legend's too).
int overlayScale(int width, int height);

/// Draws `overlays` into `image` (lines `scale` pixels wide, text at `scale`).
void drawOverlays(Image& image, const OverlayPicture& overlays, int scale);

}  // namespace plume::render
