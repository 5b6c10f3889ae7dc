#version 450 core
// SPDX-License-Identifier: MIT
// Each face's distance from the eye along the pixel's ray, blended with GL_MIN into (t, -t):
// the first entry into and the last exit from the bricks the march samples (render/src/RayBounds.h).
in vec3 vPos;
uniform vec3 uEye;
layout(location = 0) out vec2 bounds;

void main() {
    float t = length(vPos - uEye);
    bounds = vec2(t, -t);
}
