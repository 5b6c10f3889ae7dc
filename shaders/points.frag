#version 450 core
// SPDX-License-Identifier: MIT
// Round points, flat colour (the papers' point-cloud views).
flat in vec3 vColour;
out vec4 fragColour;
void main() {
    vec2 q = gl_PointCoord * 2.0 - 1.0;
    if (dot(q, q) > 1.0) discard;
    fragColour = vec4(vColour, 1.0);
}
