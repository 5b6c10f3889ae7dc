#version 450 core
// SPDX-License-Identifier: MIT
// The plain point cloud (issue 8): one GL point per particle from the same buffers (as vertex
// attributes) and colour mapping as the spheres; highlighted particles are drawn again, larger,
// in their colour (an index list of them).
layout(location = 0) in vec3 aPosition;
layout(location = 1) in float aColour;
layout(location = 6) in float aMask;  // 0 or 1 (uint8, normalised)

uniform mat4 uViewProj;
uniform float uPointSize;  // pixels
uniform bool uHasColour, uHighlightPass;
uniform float uHighlightScale;
uniform vec2 uColourRange;
uniform vec3 uUniformColour, uHighlightColour;
uniform sampler2D uColourMap;

flat out vec3 vColour;

vec3 mapColour(float v) {
    if (isnan(v) || isinf(v)) return vec3(0.55);
    float t = clamp((v - uColourRange.x) / max(uColourRange.y - uColourRange.x, 1e-30), 0.0, 1.0);
    return texture(uColourMap, vec2(t * (255.0 / 256.0) + 0.5 / 256.0, 0.5)).rgb;
}

void main() {
    if (!uHighlightPass && aMask > 0.5) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
        return;
    }
    vColour = uHighlightPass ? uHighlightColour : uHasColour ? mapColour(aColour) : uUniformColour;
    gl_PointSize = uHighlightPass ? uPointSize * uHighlightScale : uPointSize;
    gl_Position = uViewProj * vec4(aPosition, 1.0);
}
