// SPDX-License-Identifier: MIT
#include "plume/render/Overlays.h"

#include <glm/glm.hpp>

#include <cmath>
#include <cstdio>

#include "ImageDraw.h"

namespace plume::render {

namespace {

glm::dmat4 matrix(const float m[16]) {
    glm::dmat4 out;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) out[c][r] = double(m[4 * c + r]);
    return out;
}

/// The box's twelve edges through `viewProj`, in picture pixels (y down); edges with an end
/// behind the eye are left out.
void outline(OverlayPicture& out, const glm::dmat4& viewProj, const glm::dvec3& lo,
             const glm::dvec3& hi, int w, int h) {
    auto corner = [&](int i) {
        return glm::dvec3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
    };
    for (int i = 0; i < 8; ++i)
        for (const int bit : {1, 2, 4}) {
            if (i & bit) continue;
            const glm::dvec4 a = viewProj * glm::dvec4(corner(i), 1.0),
                             b = viewProj * glm::dvec4(corner(i | bit), 1.0);
            if (a.w <= 1e-9 || b.w <= 1e-9) continue;
            out.lines.push_back({(a.x / a.w * 0.5 + 0.5) * w,
                                 (0.5 - a.y / a.w * 0.5) * h,
                                 (b.x / b.w * 0.5 + 0.5) * w,
                                 (0.5 - b.y / b.w * 0.5) * h,
                                 {110, 110, 110}});
        }
}

/// x, y, z as the camera turns them, from a corner `size` pixels wide.
void triad(OverlayPicture& out, const glm::dmat4& view, int h, int scale) {
    const double size = 28.0 * scale, cx = 14.0 * scale + size, cy = h - 14.0 * scale - size;
    const std::array<std::uint8_t, 3> colours[3] = {{220, 50, 47}, {40, 160, 60}, {38, 110, 220}};
    const char* names[3] = {"X", "Y", "Z"};
    for (int a = 0; a < 3; ++a) {
        glm::dvec4 axis(0.0);
        axis[a] = 1.0;
        const glm::dvec4 e = view * axis;  // direction in eye space: x right, y up
        const double x = cx + size * e.x, y = cy - size * e.y;
        out.lines.push_back({cx, cy, x, y, colours[a]});
        out.texts.push_back({x + (e.x >= 0 ? 2.0 : -7.0) * scale,
                             y - (e.y >= 0 ? 9.0 : 0.0) * scale, names[a], colours[a]});
    }
}

}  // namespace

std::string timeLabel(double time, std::size_t step, std::size_t first, std::size_t last) {
    char b[128];
    std::snprintf(b, sizeof b, "t = %.6g   step %zu of %zu..%zu", time, step, first, last);
    return b;
}

OverlayPicture overlayGeometry(const Scene& scene, const ViewSetup& view, const double lo[3],
                               const double hi[3], const double origin[3], int width, int height,
                               const std::string& label, int scale) {
    OverlayPicture out;
    if (scene.overlays.outline) {
        glm::dvec3 l(lo[0], lo[1], lo[2]), h(hi[0], hi[1], hi[2]);
        if (const auto& f = scene.camera.frame) {
            const glm::dvec3 o(origin[0], origin[1], origin[2]);
            l = glm::dvec3(f->lo[0], f->lo[1], f->lo[2]) - o,
            h = glm::dvec3(f->hi[0], f->hi[1], f->hi[2]) - o;
        }
        if (l.x <= h.x) outline(out, matrix(view.viewProj), l, h, width, height);
    }
    if (scene.overlays.axes) triad(out, matrix(view.view), height, scale);
    if (scene.overlays.timeLabel && !label.empty()) {
        const double bg = scene.background[0] + scene.background[1] + scene.background[2];
        const std::uint8_t ink = bg > 1.5 ? 20 : 235;  // dark on a light background, else light
        out.texts.push_back({8.0 * scale, 8.0 * scale, label, {ink, ink, ink}});
    }
    return out;
}

int overlayScale(int width, int height) {
    return draw::textScale(width, height);
}

void drawOverlays(Image& image, const OverlayPicture& overlays, int scale) {
    for (const OverlayLine& l : overlays.lines)
        draw::line(image, l.x0, l.y0, l.x1, l.y1, scale, l.colour);
    for (const OverlayText& t : overlays.texts)
        draw::text(image, int(std::lround(t.x)), int(std::lround(t.y)), t.text, scale, t.colour);
}

}  // namespace plume::render
