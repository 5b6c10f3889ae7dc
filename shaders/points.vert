#version 450 core
// SPDX-License-Identifier: MIT
// The plain point cloud (issue 8): one GL point per particle from the same storage buffers and
// colour mapping as the spheres; highlighted particles are drawn again, larger, in their colour.
layout(std430, binding = 0) readonly buffer Positions { float pos[]; };
layout(std430, binding = 1) readonly buffer Colours { float colourValue[]; };
layout(std430, binding = 4) readonly buffer Mask { uint mask[]; };
layout(std430, binding = 5) readonly buffer Selected { uint selected[]; };

uniform mat4 uViewProj;
uniform float uPointSize;  // pixels
uniform bool uHasColour, uHasMask, uHighlightPass;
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
    uint i = uHighlightPass ? selected[gl_VertexID] : uint(gl_VertexID);
    bool highlighted = uHasMask && ((mask[i >> 2] >> (8u * (i & 3u))) & 0xffu) != 0u;
    if (!uHighlightPass && highlighted) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
        return;
    }
    vColour = uHighlightPass ? uHighlightColour : uHasColour ? mapColour(colourValue[i]) : uUniformColour;
    gl_PointSize = uHighlightPass ? uPointSize * uHighlightScale : uPointSize;
    gl_Position = uViewProj * vec4(pos[3u * i], pos[3u * i + 1u], pos[3u * i + 2u], 1.0);
}
