// SPDX-License-Identifier: MIT
#include "ImageDraw.h"

#include <algorithm>
#include <cmath>
#include <vector>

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

namespace plume::render::draw {

void fill(Image& img, int x0, int y0, int x1, int y1, const Rgb& c) {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, img.width),
    y1 = std::min(y1, img.height);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            std::uint8_t* p =
                &img.rgba[(std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 4];
            p[0] = c[0], p[1] = c[1], p[2] = c[2], p[3] = 255;
        }
}

void line(Image& img, double x0, double y0, double x1, double y1, int width, const Rgb& c) {
    if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1))
        return;
    const double length = std::hypot(x1 - x0, y1 - y0);
    const int n = std::min(int(std::ceil(length)) + 1, 1 << 16);
    const int lo = -(width - 1) / 2, hi = width / 2;
    for (int i = 0; i <= n; ++i) {
        const double t = n > 0 ? double(i) / n : 0.0;
        const int x = int(std::lround(x0 + t * (x1 - x0))),
                  y = int(std::lround(y0 + t * (y1 - y0)));
        fill(img, x + lo, y + lo, x + hi + 1, y + hi + 1, c);
    }
}

void text(Image& img, int x, int y, const std::string& s, int scale, const Rgb& c) {
    std::vector<char> buf(s.size() * 300 + 64);
    std::string copy = s;
    const int quads = stb_easy_font_print(0, 0, copy.data(), nullptr, buf.data(), int(buf.size()));
    const float* v = reinterpret_cast<const float*>(buf.data());
    for (int q = 0; q < quads; ++q) {
        const float* a = v + q * 16;  // 4 vertices of 16 bytes: x, y, z, rgba
        const float qx0 = a[0], qy0 = a[1], qx1 = a[8], qy1 = a[9];
        fill(img, x + int(std::lround(qx0 * float(scale))),
             y + int(std::lround(qy0 * float(scale))), x + int(std::lround(qx1 * float(scale))),
             y + int(std::lround(qy1 * float(scale))), c);
    }
}

int textWidth(const std::string& s, int scale) {
    std::string copy = s;
    return stb_easy_font_width(copy.data()) * scale;
}

int textScale(int width, int height) {
    return std::max(1, int(std::lround(double(std::min(width, height)) / 300.0)));
}

}  // namespace plume::render::draw
