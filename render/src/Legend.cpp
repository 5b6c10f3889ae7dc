// SPDX-License-Identifier: MIT
// The colour legend drawn into a rendered picture on the CPU (bar, ticks, range, attribute
// name): a headless picture carries its own key, its text scaled with the picture.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "ImageDraw.h"
#include "plume/render/FrameRenderer.h"

namespace plume::render {

namespace {

std::string number(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", std::abs(v) < 1e-12 ? 0.0 : v);
    return b;
}

}  // namespace

std::vector<double> legendTicks(double lo, double hi, int most) {
    std::vector<double> ticks;
    if (!(hi > lo) || !std::isfinite(hi - lo) || most < 2) return {lo, hi};
    const double raw = (hi - lo) / double(most - 1);
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (const double m : {1.0, 2.0, 2.5, 5.0, 10.0})
        if (m * mag >= raw) {
            step = m * mag;
            break;
        }
    for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step)
        ticks.push_back(t);
    return ticks;
}

void drawLegend(Image& img, const ColourMap& map, const std::string& label, double lo, double hi) {
    if (img.width < 64 || img.height < 40) return;  // too small to carry a key
    const int s = draw::textScale(img.width, img.height);
    const int margin = 6 * s, pad = 3 * s, barH = 8 * s, tickH = 3 * s, textH = 7 * s;
    const int barW = std::min(std::max(img.width / 3, 48 * s), img.width - 2 * margin - 2 * pad);
    // The end labels stick out of the bar by half their width: the box makes room for them.
    const std::string loText = number(lo), hiText = number(hi);
    const int overhang = std::max(draw::textWidth(loText, s), draw::textWidth(hiText, s)) / 2 + s;
    const int boxW = std::max(barW + 2 * overhang, draw::textWidth(label, s)) + 2 * pad;
    const int boxH = pad + textH + 2 * s + barH + tickH + s + textH + pad;
    const int bx1 = img.width - margin, by1 = img.height - margin, bx0 = std::max(bx1 - boxW, 0),
              by0 = by1 - boxH;
    const draw::Rgb ink{20, 20, 20}, paper{255, 255, 255};
    draw::fill(img, bx0, by0, bx1, by1, paper);
    const int x0 = bx1 - pad - overhang - barW, y0 = by0 + pad + textH + 2 * s;
    draw::text(img, bx0 + pad, by0 + pad, label, s, ink);
    for (int x = 0; x < barW; ++x) {
        const auto c = map.at(double(x) / double(std::max(barW - 1, 1)));
        draw::fill(img, x0 + x, y0, x0 + x + 1, y0 + barH,
                   {std::uint8_t(std::lround(c[0] * 255)), std::uint8_t(std::lround(c[1] * 255)),
                    std::uint8_t(std::lround(c[2] * 255))});
    }
    // Ticks at round numbers between the ends, labelled where they do not crowd the ends.
    auto xOf = [&](double v) {
        return x0 + int(std::lround((v - lo) / (hi - lo) * double(barW - 1)));
    };
    auto tick = [&](double v, const std::string& t) {
        const int x = hi > lo ? xOf(v) : x0;
        draw::fill(img, x - (s - 1) / 2, y0 + barH, x + s / 2 + 1, y0 + barH + tickH, ink);
        draw::text(img, x - draw::textWidth(t, s) / 2, y0 + barH + tickH + s, t, s, ink);
        return std::pair(x - draw::textWidth(t, s) / 2, x + draw::textWidth(t, s) / 2);
    };
    const auto left = tick(lo, loText);
    const auto right = hi > lo ? tick(hi, hiText) : left;
    int lastEnd = left.second;
    for (const double v : legendTicks(lo, hi, 5)) {
        const std::string t = number(v);
        const int x = xOf(v), w = draw::textWidth(t, s);
        if (x - w / 2 < lastEnd + 3 * s || x + w / 2 > right.first - 3 * s) continue;
        lastEnd = tick(v, t).second;
    }
}

}  // namespace plume::render
