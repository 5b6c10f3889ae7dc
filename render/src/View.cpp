// SPDX-License-Identifier: MIT
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

#include "plume/render/VolumeRenderer.h"

namespace plume::render {

double fitDistance(const Scene& scene, const double lo[3], const double hi[3], double aspect) {
    glm::dvec3 l(lo[0], lo[1], lo[2]), h(hi[0], hi[1], hi[2]);
    if (!(l.x <= h.x)) l = h = glm::dvec3(0.0);
    const double radius = std::max(0.5 * glm::length(h - l), 1e-9);
    const double fov = glm::radians(scene.camera.fovDeg);
    return 1.05 * radius / std::sin(0.5 * std::min(fov, fov * aspect));
}

ViewSetup viewFor(const Scene& scene, const double lo[3], const double hi[3], const double frameOrigin[3],
                  double aspect) {
    const Camera& c = scene.camera;
    glm::dvec3 l(lo[0], lo[1], lo[2]), h(hi[0], hi[1], hi[2]);
    if (!(l.x <= h.x)) l = h = glm::dvec3(0.0);  // empty: look at the origin
    const glm::dvec3 target = c.target ? glm::dvec3((*c.target)[0] - frameOrigin[0], (*c.target)[1] - frameOrigin[1],
                                                    (*c.target)[2] - frameOrigin[2])
                                       : 0.5 * (l + h);
    const double radius = std::max(0.5 * glm::length(h - l), 1e-9);
    const double fov = glm::radians(c.fovDeg);
    const double distance = c.distance > 0 ? c.distance : fitDistance(scene, lo, hi, aspect);
    const double az = glm::radians(c.azimuthDeg), el = glm::radians(c.elevationDeg);
    const glm::dvec3 eye = target + distance * glm::dvec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const glm::dmat4 view = glm::lookAt(eye, target, glm::dvec3(c.up[0], c.up[1], c.up[2]));
    const double nearPlane = std::max(distance - 2.0 * radius, distance * 1e-3);
    const double farPlane = distance + 2.0 * radius;
    const glm::dmat4 proj = glm::perspective(fov, aspect, nearPlane, farPlane);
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
