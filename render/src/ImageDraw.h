// SPDX-License-Identifier: MIT
// Drawing into an Image on the CPU: boxes, lines and text (stb_easy_font quads, no font files),
// what the legend and the overlays of a headless picture are made of. Private to render/.
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "plume/render/Image.h"

namespace plume::render::draw {

using Rgb = std::array<std::uint8_t, 3>;

/// Fills [x0, x1) x [y0, y1), clipped to the image.
void fill(Image& img, int x0, int y0, int x1, int y1, const Rgb& c);
/// A line `width` pixels wide from (x0, y0) to (x1, y1), clipped to the image.
void line(Image& img, double x0, double y0, double x1, double y1, int width, const Rgb& c);
/// Text with its top left at (x, y), `scale` pixels per font unit (a glyph is about 7 units tall).
void text(Image& img, int x, int y, const std::string& s, int scale, const Rgb& c);
int textWidth(const std::string& s, int scale);
/// The text scale a picture of this size calls for: its shorter side / 300, at least 1.
int textScale(int width, int height);

}  // namespace plume::render::draw
