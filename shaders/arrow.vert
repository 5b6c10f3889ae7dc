#version 450 core
// SPDX-License-Identifier: MIT
// Trajectory arrows (first paper, section 4.4): each instance is one arrow, its reference
// pathline read from the SSBO; the vertex shader expands every segment into a quad
// perpendicular to the trajectory and facing the viewer (the side vector is cross(segment,
// towards the eye)), and the last positions into a head. No per-arrow draw calls.
layout(std430, binding = 0) readonly buffer Arrows { float pos[]; };
uniform mat4 uViewProj;
uniform vec3 uEye;
uniform int uWindow;          // positions per arrow (>= 2)
uniform float uHalfWidth;     // shaft, world units
uniform float uHeadLength;    // world units
uniform float uHeadHalfWidth; // world units
out vec3 vEdge;               // distances to the outline's edges (world units), interpolated

vec3 P(int a, int s) {
    int b = 3 * (a * uWindow + s);
    return vec3(pos[b], pos[b + 1], pos[b + 2]);
}

vec3 sideOf(vec3 d, vec3 at) {
    vec3 s = cross(d, uEye - at);
    float l = length(s);
    return l > 1e-30 ? s / l : vec3(0.0);  // along the view ray: the quad collapses
}

void main() {
    int a = gl_InstanceID, v = gl_VertexID, segs = uWindow - 1;
    int seg = v / 6, corner = v % 6;
    vec3 tip = P(a, segs), prev = P(a, segs - 1);
    float lastLen = length(tip - prev);
    vec3 lastDir = lastLen > 0.0 ? (tip - prev) / lastLen : vec3(0.0);
    float headLen = min(uHeadLength, lastLen);
    vec3 base = tip - lastDir * headLen;
    const float far = 1e30;
    vec3 p;
    if (seg < segs) {  // shaft: segment seg, the last one ending at the head's base
        vec3 s0 = P(a, seg), s1 = seg == segs - 1 ? base : P(a, seg + 1);
        vec3 side = sideOf(s1 - s0, 0.5 * (s0 + s1));
        // corners 0 1 2 / 3 4 5: (start, -), (start, +), (end, -) / (end, -), (start, +), (end, +)
        bool atEnd = corner == 2 || corner == 3 || corner == 5;
        float across = (corner == 1 || corner == 4 || corner == 5) ? 1.0 : -1.0;
        p = (atEnd ? s1 : s0) + across * uHalfWidth * side;
        float tail = seg == 0 ? (atEnd ? length(s1 - s0) : 0.0) : far;
        vEdge = vec3((1.0 + across) * uHalfWidth, (1.0 - across) * uHalfWidth, tail);
    } else {  // head: base left, base right, tip; each vertex carries its distance to the opposite edge
        vec3 side = sideOf(lastDir, base);
        float hw = uHeadHalfWidth, slant = 2.0 * hw * headLen / max(sqrt(headLen * headLen + hw * hw), 1e-30);
        if (corner == 0) p = base - hw * side, vEdge = vec3(slant, 0.0, 0.0);
        else if (corner == 1) p = base + hw * side, vEdge = vec3(0.0, slant, 0.0);
        else p = tip, vEdge = vec3(0.0, 0.0, headLen);
    }
    gl_Position = uViewProj * vec4(p, 1.0);
}
