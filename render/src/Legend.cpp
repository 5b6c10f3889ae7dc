// SPDX-License-Identifier: MIT
// The colour legend drawn into a rendered picture on the CPU (bar, range, attribute name): a
// headless picture carries its own key. Text from stb_easy_font (quads, no font files).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "plume/render/FrameRenderer.h"

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wuseless-cast"
#endif
#include <stb/stb_easy_font.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace plume::render {

namespace {

void fill(Image& img, int x0, int y0, int x1, int y1, const std::array<std::uint8_t, 3>& c) {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, img.width), y1 = std::min(y1, img.height);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            std::uint8_t* p = &img.rgba[(std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 4];
            p[0] = c[0], p[1] = c[1], p[2] = c[2], p[3] = 255;
        }
}

/// Text with its top left at (x, y), `scale` pixels per font unit.
void text(Image& img, int x, int y, const std::string& s, int scale, const std::array<std::uint8_t, 3>& c) {
    std::vector<char> buf(s.size() * 300 + 64);
    std::string copy = s;
    const int quads = stb_easy_font_print(0, 0, copy.data(), nullptr, buf.data(), int(buf.size()));
    const float* v = reinterpret_cast<const float*>(buf.data());
    for (int q = 0; q < quads; ++q) {
        const float* a = v + q * 16;  // 4 vertices of 16 bytes: x, y, z, rgba
        const float qx0 = a[0], qy0 = a[1], qx1 = a[8], qy1 = a[9];
        fill(img, x + int(std::lround(qx0 * float(scale))), y + int(std::lround(qy0 * float(scale))),
             x + int(std::lround(qx1 * float(scale))), y + int(std::lround(qy1 * float(scale))), c);
    }
}

int textWidth(const std::string& s, int scale) {
    std::string copy = s;
    return stb_easy_font_width(copy.data()) * scale;
}

std::string number(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
}

}  // namespace

void drawLegend(Image& img, const ColourMap& map, const std::string& label, double lo, double hi) {
    if (img.width < 64 || img.height < 40) return;  // too small to carry a key
    const int scale = img.height >= 400 ? 2 : 1;
    const int barW = std::max(img.width / 3, 48), barH = 8 * scale, margin = 6 * scale;
    const int x0 = img.width - barW - margin, y0 = img.height - margin - barH - 9 * scale;
    const std::array<std::uint8_t, 3> ink{20, 20, 20}, paper{255, 255, 255};
    fill(img, x0 - 2 * scale, y0 - 11 * scale, img.width - margin + 2 * scale, img.height - margin + 2 * scale, paper);
    for (int x = 0; x < barW; ++x) {
        const auto c = map.at(double(x) / double(std::max(barW - 1, 1)));
        fill(img, x0 + x, y0, x0 + x + 1, y0 + barH,
             {std::uint8_t(std::lround(c[0] * 255)), std::uint8_t(std::lround(c[1] * 255)), std::uint8_t(std::lround(c[2] * 255))});
    }
    text(img, x0, y0 - 10 * scale, label, scale, ink);
    text(img, x0, y0 + barH + 2 * scale, number(lo), scale, ink);
    const std::string h = number(hi);
    text(img, x0 + barW - textWidth(h, scale), y0 + barH + 2 * scale, h, scale, ink);
}

}  // namespace plume::render
