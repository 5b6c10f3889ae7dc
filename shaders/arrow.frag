#version 450 core
// SPDX-License-Identifier: MIT
// Flat-shaded arrow with a darker outline, opaque, premultiplied (GeometryLayer.h).
in vec3 vEdge;
out vec4 fragColour;
uniform vec3 uColour;
uniform vec3 uOutlineColour;
uniform float uOutline;  // outline width, world units
void main() {
    float edge = min(min(vEdge.x, vEdge.y), vEdge.z);
    fragColour = vec4(edge < uOutline ? uOutlineColour : uColour, 1.0);
}
