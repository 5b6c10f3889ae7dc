#version 450 core
// SPDX-License-Identifier: MIT
// Sphere and ellipsoid impostors (issue 8), one instance of a 4-vertex strip per particle, all
// per-particle data in shader storage buffers (no per-particle draw calls). The quad faces the
// eye and sits at the glyph's front, sized to cover the cone of rays that can hit its bounding
// sphere; spheres.frag intersects each ray with the glyph and writes the exact depth.
layout(std430, binding = 0) readonly buffer Positions { float pos[]; };        // xyz, frame-relative
layout(std430, binding = 1) readonly buffer Colours { float colourValue[]; };  // colour attribute
layout(std430, binding = 2) readonly buffer Radii { float radiusValue[]; };    // radius attribute
layout(std430, binding = 3) readonly buffer Axes { float axes[]; };            // 9 per particle
layout(std430, binding = 4) readonly buffer Mask { uint mask[]; };             // highlight bits, 1 per particle
layout(std430, binding = 5) readonly buffer Selected { uint selected[]; };     // highlighted indices
layout(std430, binding = 6) readonly buffer Occlusion { uint occlusion[]; };   // AO per particle, uint8 x 4

uniform mat4 uViewProj;
uniform vec3 uEye;
uniform float uRadius;        // global radius (world units)
uniform bool uHasColour, uHasRadius, uHasAxes, uHasMask, uHasOcclusion;
uniform bool uHighlightPass;  // draw the selected particles only, larger and in uHighlightColour
uniform float uHighlightScale;
uniform vec2 uColourRange;
uniform vec3 uUniformColour, uHighlightColour;
uniform sampler2D uColourMap;
uniform float uPixelScale, uSpriteLimit;  // > 0: skip the glyphs sprites.vert draws (same size test)

out vec3 vWorld;
flat out vec3 vCentre;
flat out vec4 vColour;        // rgb, occlusion
flat out mat3 vInvAxes;       // world -> unit-sphere space (ellipsoids); identity / radius for spheres

#include "sprite_size.glsl"

vec3 mapColour(float v) {
    if (isnan(v) || isinf(v)) return vec3(0.55);  // a non-finite value: grey, never a colour of the map
    float t = clamp((v - uColourRange.x) / max(uColourRange.y - uColourRange.x, 1e-30), 0.0, 1.0);
    return texture(uColourMap, vec2(t * (255.0 / 256.0) + 0.5 / 256.0, 0.5)).rgb;
}

void main() {
    uint i = uHighlightPass ? selected[gl_InstanceID] : uint(gl_InstanceID);
    vec3 c = vec3(pos[3u * i], pos[3u * i + 1u], pos[3u * i + 2u]);
    float r = uHasRadius ? radiusValue[i] : uRadius;
    bool highlighted = uHasMask && ((mask[i >> 2] >> (8u * (i & 3u))) & 0xffu) != 0u;
    if (uHighlightPass) r *= uHighlightScale;
    mat3 M = mat3(r);  // columns: the glyph's semi-axes
    if (uHasAxes)
        M = r * mat3(axes[9u * i + 0u], axes[9u * i + 1u], axes[9u * i + 2u], axes[9u * i + 3u], axes[9u * i + 4u],
                     axes[9u * i + 5u], axes[9u * i + 6u], axes[9u * i + 7u], axes[9u * i + 8u]);
    float R = uHasAxes ? max(length(M[0]), max(length(M[1]), length(M[2]))) : r;
    vec3 toEye = uEye - c;
    float d = length(toEye);
    // Nothing to draw: no radius, the eye inside the glyph, or (main pass) a highlighted particle
    // that the highlight pass draws larger. A vertex outside the clip volume drops the quad.
    if (!(R > 0.0) || d <= R * 1.0001 || (!uHighlightPass && highlighted) || isnan(d)) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
        return;
    }
    if (uSpriteLimit > 0.0) {
        vec4 clip = uViewProj * vec4(c, 1.0);
        float size = spriteSize(R, clip.w, distance(uEye, c), uPixelScale);
        if (size <= uSpriteLimit) {
            gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
            return;
        }
    }
    vec3 w = toEye / d;
    vec3 up = abs(w.z) < 0.9 ? vec3(0, 0, 1) : vec3(1, 0, 0);
    vec3 u = normalize(cross(up, w)), v = cross(w, u);
    float halfSize = R * sqrt((d - R) / (d + R)) * 1.01;  // the cone's radius at the glyph's front
    vec2 corner = vec2(gl_VertexID & 1, gl_VertexID >> 1) * 2.0 - 1.0;
    vWorld = c + w * R + halfSize * (corner.x * u + corner.y * v);
    vCentre = c;
    if (uHasAxes) vInvAxes = inverse(M);
    else vInvAxes = mat3(1.0 / r);
    vec3 col = uHighlightPass ? uHighlightColour : uHasColour ? mapColour(colourValue[i]) : uUniformColour;
    float ao = uHasOcclusion && !uHighlightPass ? float((occlusion[i >> 2] >> (8u * (i & 3u))) & 0xffu) / 255.0 : 0.0;
    vColour = vec4(col, ao);
    gl_Position = uViewProj * vec4(vWorld, 1.0);
}
