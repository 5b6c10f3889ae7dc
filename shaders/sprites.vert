#version 450 core
// SPDX-License-Identifier: MIT
// Sphere and ellipsoid impostors as point sprites (issue 8): one vertex per particle, fed by
// instanced-free vertex attributes from the same buffers as spheres.vert. On llvmpipe vertex
// work runs on one thread while fragments run on all, so one vertex per sphere instead of four
// (and attribute fetch instead of storage-buffer loads) is what makes a million spheres cheap.
// The sprite covers the glyph's bounding sphere; spheres.frag ray-casts the glyph with exact
// depth. Glyphs too large for a sprite are drawn by spheres.vert (FrameRenderer decides).
layout(location = 0) in vec3 aPosition;
layout(location = 1) in float aColour;
layout(location = 2) in float aRadius;
layout(location = 3) in vec3 aAxis0;
layout(location = 4) in vec3 aAxis1;
layout(location = 5) in vec3 aAxis2;
layout(location = 6) in float aMask;       // 0 or 1 (uint8, normalised)
layout(location = 7) in float aOcclusion;  // 0..1 (uint8, normalised)

uniform mat4 uViewProj;
uniform vec3 uEye;
uniform float uRadius;
uniform bool uHasColour, uHasRadius, uHasAxes, uHasOcclusion, uHighlightPass;
uniform float uHighlightScale;
uniform vec2 uColourRange;
uniform vec3 uUniformColour, uHighlightColour;
uniform sampler2D uColourMap;
uniform float uPixelScale;  // pixels per unit of (length / view depth): proj[1][1] * height / 2
uniform float uMaxPointSize;

out vec3 vWorld;   // unused here (spheres.frag reads it for quads only)
flat out vec3 vCentre;
flat out vec4 vColour;
flat out mat3 vInvAxes;

#include "sprite_size.glsl"

vec3 mapColour(float v) {
    if (isnan(v) || isinf(v)) return vec3(0.55);
    float t = clamp((v - uColourRange.x) / max(uColourRange.y - uColourRange.x, 1e-30), 0.0, 1.0);
    return texture(uColourMap, vec2(t * (255.0 / 256.0) + 0.5 / 256.0, 0.5)).rgb;
}

void main() {
    float r = uHasRadius ? aRadius : uRadius;
    if (uHighlightPass) r *= uHighlightScale;
    float R = r;
    if (uHasAxes) {
        mat3 M = r * mat3(aAxis0, aAxis1, aAxis2);
        R = max(length(M[0]), max(length(M[1]), length(M[2])));
        vInvAxes = inverse(M);
    } else {
        vInvAxes = mat3(1.0 / r);
    }
    vec4 clip = uViewProj * vec4(aPosition, 1.0);
    float d = distance(uEye, aPosition);
    float size = spriteSize(R, clip.w, d, uPixelScale);
    if (!(R > 0.0) || d <= R * 1.0001 || (!uHighlightPass && aMask > 0.5) || size > uMaxPointSize || isnan(size)) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // dropped (too large ones: the quad pass draws them)
        gl_PointSize = 1.0;
        return;
    }
    gl_PointSize = size;
    // The sprite's own depth is the bounding sphere's front, never behind the glyph's surface:
    // with spheres.frag's depth_greater layout the depth test may reject hidden sprites early.
    vec4 front = uViewProj * vec4(aPosition + (uEye - aPosition) * (R / d), 1.0);
    gl_Position = vec4(clip.xy, front.z / front.w * clip.w, clip.w);
    vWorld = aPosition;
    vCentre = aPosition;
    vec3 col = uHighlightPass ? uHighlightColour : uHasColour ? mapColour(aColour) : uUniformColour;
    vColour = vec4(col, uHasOcclusion && !uHighlightPass ? aOcclusion : 0.0);
}
