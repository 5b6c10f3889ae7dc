// SPDX-License-Identifier: MIT
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "plume/Error.h"
#include "plume/render/Framing.h"
#include "plume/render/VolumeRenderer.h"

namespace plume::render {

namespace {

glm::dvec3 vec(const std::array<double, 3>& a) {
    return {a[0], a[1], a[2]};
}
std::array<double, 3> arr(const glm::dvec3& v) {
    return {v.x, v.y, v.z};
}

/// The eight corners of [lo, hi].
std::array<glm::dvec3, 8> corners(const glm::dvec3& lo, const glm::dvec3& hi) {
    std::array<glm::dvec3, 8> c;
    for (int i = 0; i < 8; ++i)
        c[std::size_t(i)] = {i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z};
    return c;
}

struct Frame {
    glm::dvec3 lo, hi;   // the framed box, frame-relative
    bool tight = false;  // camera.frame: fit every corner; else the bounding sphere of lo / hi
};

Frame framedBox(const Camera& c, const double lo[3], const double hi[3], const double origin[3]) {
    glm::dvec3 l(lo[0], lo[1], lo[2]), h(hi[0], hi[1], hi[2]);
    if (!(l.x <= h.x)) l = h = glm::dvec3(0.0);  // empty: look at the origin
    if (!c.frame) return {l, h, false};
    const glm::dvec3 o(origin[0], origin[1], origin[2]);
    return {vec(c.frame->lo) - o, vec(c.frame->hi) - o, true};
}

/// The distance at which every corner of the box lies inside the picture (4 % margin).
double tightFit(const Frame& f, const glm::dvec3& target, const CameraBasis& b, double fov,
                double aspect) {
    const double ty = std::tan(0.5 * fov), tx = ty * aspect;
    const glm::dvec3 r = vec(b.right), u = vec(b.up), k = vec(b.back);
    double d = 0, zMax = -std::numeric_limits<double>::infinity();
    for (const glm::dvec3& p : corners(f.lo, f.hi)) {
        const glm::dvec3 q = p - target;
        const double z = glm::dot(q, k);
        zMax = std::max(zMax, z);
        d = std::max({d, z + 1.04 * std::abs(glm::dot(q, r)) / tx,
                      z + 1.04 * std::abs(glm::dot(q, u)) / ty});
    }
    return std::max({d, zMax + 1e-3 * glm::length(f.hi - f.lo), 1e-9});
}

}  // namespace

ViewDirection parseViewDirection(const std::string& text) {
    for (const ViewDirection d :
         {ViewDirection::PlusX, ViewDirection::MinusX, ViewDirection::PlusY, ViewDirection::MinusY,
          ViewDirection::PlusZ, ViewDirection::MinusZ, ViewDirection::Iso})
        if (text == viewDirectionName(d)) return d;
    throw plume::UsageError(
        "--view '" + text +
        "': expected +x, -x, +y, -y, +z, -z or iso (the direction the camera looks along)");
}

const char* viewDirectionName(ViewDirection d) noexcept {
    switch (d) {
        case ViewDirection::PlusX:
            return "+x";
        case ViewDirection::MinusX:
            return "-x";
        case ViewDirection::PlusY:
            return "+y";
        case ViewDirection::MinusY:
            return "-y";
        case ViewDirection::PlusZ:
            return "+z";
        case ViewDirection::MinusZ:
            return "-z";
        case ViewDirection::Iso:
            break;
    }
    return "iso";
}

void applyViewDirection(Camera& c, ViewDirection d) {
    // The eye sits opposite the direction of view; elevation stops short of the pole, where the
    // +z up vector would be parallel to the view.
    c.up = {0, 0, 1};
    switch (d) {
        case ViewDirection::PlusX:
            c.azimuthDeg = 180, c.elevationDeg = 0;
            break;
        case ViewDirection::MinusX:
            c.azimuthDeg = 0, c.elevationDeg = 0;
            break;
        case ViewDirection::PlusY:
            c.azimuthDeg = -90, c.elevationDeg = 0;
            break;
        case ViewDirection::MinusY:
            c.azimuthDeg = 90, c.elevationDeg = 0;
            break;
        case ViewDirection::PlusZ:
            c.azimuthDeg = 90, c.elevationDeg = -89.9;
            break;  // from below, +y up
        case ViewDirection::MinusZ:
            c.azimuthDeg = -90, c.elevationDeg = 89.9;
            break;  // from above, +y up
        case ViewDirection::Iso:
            c.azimuthDeg = 45, c.elevationDeg = 35.26438968;
            break;
    }
}

CameraBasis cameraBasis(const Camera& c) {
    const double az = glm::radians(c.azimuthDeg), el = glm::radians(c.elevationDeg);
    const glm::dvec3 back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    glm::dvec3 up = vec(c.up);
    if (!(glm::length(glm::cross(-back, up)) > 1e-12))
        up = std::abs(back.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0);
    const glm::dvec3 right = glm::normalize(glm::cross(-back, up));  // as glm::lookAt
    return {arr(right), arr(glm::cross(right, -back)), arr(back)};
}

CameraPlacement placeCamera(const Camera& c, const double lo[3], const double hi[3],
                            const double origin[3], double aspect) {
    const Frame f = framedBox(c, lo, hi, origin);
    const glm::dvec3 target = c.target
                                  ? vec(*c.target) - glm::dvec3(origin[0], origin[1], origin[2])
                                  : 0.5 * (f.lo + f.hi);
    if (c.distance > 0) return {arr(target), c.distance};
    const double fov = glm::radians(c.fovDeg);
    double fit;
    if (f.tight) {
        fit = tightFit(f, target, cameraBasis(c), fov, aspect);
    } else {
        const double radius = std::max(0.5 * glm::length(f.hi - f.lo), 1e-9);
        fit = 1.05 * radius / std::sin(0.5 * std::min(fov, fov * aspect));
    }
    return {arr(target), fit / (c.zoom > 0 ? c.zoom : 1.0)};
}

double fitDistance(const Scene& scene, const double lo[3], const double hi[3], double aspect) {
    const double origin[3] = {0, 0, 0};
    Camera c = scene.camera;
    c.distance = 0, c.zoom = 1, c.frame.reset(), c.target.reset();
    return placeCamera(c, lo, hi, origin, aspect).distance;
}

void pinCamera(Camera& c, const double lo[3], const double hi[3], const double origin[3],
               double aspect) {
    const CameraPlacement p = placeCamera(c, lo, hi, origin, aspect);
    if (!c.target)
        c.target = std::array<double, 3>{p.target[0] + origin[0], p.target[1] + origin[1],
                                         p.target[2] + origin[2]};
    if (c.distance <= 0) c.distance = p.distance;
}

void resetCamera(Camera& c) {
    c.target.reset(), c.distance = 0, c.zoom = 1;
}

Box padded(const Box& b, double pad) {
    Box out = b;
    for (std::size_t a = 0; a < 3; ++a) out.lo[a] -= pad, out.hi[a] += pad;
    return out;
}

ViewSetup viewFor(const Scene& scene, const double lo[3], const double hi[3],
                  const double frameOrigin[3], double aspect) {
    const Camera& c = scene.camera;
    const CameraPlacement place = placeCamera(c, lo, hi, frameOrigin, aspect);
    const glm::dvec3 target = vec(place.target);
    const double distance = place.distance;
    const CameraBasis basis = cameraBasis(c);
    const glm::dvec3 eye = target + distance * vec(basis.back);
    const glm::dmat4 view = glm::lookAt(eye, target, vec(basis.up));
    // Near and far planes around everything drawn and framed.
    glm::dvec3 l(lo[0], lo[1], lo[2]), h(hi[0], hi[1], hi[2]);
    if (!(l.x <= h.x)) l = h = glm::dvec3(0.0);
    const Frame f = framedBox(c, lo, hi, frameOrigin);
    l = glm::min(l, f.lo), h = glm::max(h, f.hi);
    const double radius = std::max(0.5 * glm::length(h - l), 1e-9);
    const double centre = glm::length(0.5 * (l + h) - eye);
    const double nearPlane = std::max(centre - 2.0 * radius, distance * 1e-3);
    const double farPlane = centre + 2.0 * radius;
    const glm::dmat4 proj = glm::perspective(glm::radians(c.fovDeg), aspect, nearPlane, farPlane);
    const glm::dmat4 viewProj = proj * view;
    const glm::dmat4 inv = glm::inverse(viewProj);
    ViewSetup v;
    for (int i = 0; i < 3; ++i) v.eye[i] = eye[i];
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) {
            v.invViewProj[4 * col + row] = float(inv[col][row]);
            v.viewProj[4 * col + row] = float(viewProj[col][row]);
            v.view[4 * col + row] = float(view[col][row]);
        }
    v.nearPlane = nearPlane, v.farPlane = farPlane;
    return v;
}

}  // namespace plume::render
