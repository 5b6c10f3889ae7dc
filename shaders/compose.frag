#version 450 core
// SPDX-License-Identifier: MIT
// The last pass of a frame (render/src/FrameRenderer.cpp): the geometry layer over the
// background, and image-space silhouettes (second paper, section 3.2). render/src/Silhouettes.cpp
// is the same edge test on the CPU: keep them in step.
//
// Edges: z is the linear eye-space depth (distance along the view axis, world units) unprojected
// from the window depth, the far plane where nothing was drawn. The 3x3 Laplacian keeps only the
// positive differences, L(p) = sum over the 8 neighbours q of max(0, z(q) - z(p)): a pixel is an
// edge where its neighbours lie *behind* it, so a depth discontinuity gives one line, on the
// near (occluding) side, and a crease gives no second line on the far side. Edge where L > uThreshold.
out vec4 fragColour;

uniform sampler2D uColour;  // premultiplied RGBA of the geometry layer
uniform sampler2D uDepth;   // window depth in [0, 1], 1 where empty
uniform bool uComposite;    // true: write layer over background; false: write edges only (discard elsewhere)
uniform bool uEdges;
uniform float uThreshold;   // world units
uniform float uNear, uFar;
uniform vec3 uBackground, uEdgeColour;

float eyeDepth(ivec2 p) {
    p = clamp(p, ivec2(0), textureSize(uDepth, 0) - 1);
    float d = texelFetch(uDepth, p, 0).r;
    return uNear * uFar / (uFar - d * (uFar - uNear));
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    if (uEdges) {
        float z = eyeDepth(p), L = 0.0;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                if (dx != 0 || dy != 0) L += max(eyeDepth(p + ivec2(dx, dy)) - z, 0.0);
        if (L > uThreshold) {
            fragColour = vec4(uEdgeColour, 1.0);
            return;
        }
    }
    if (!uComposite) discard;
    vec4 layer = texelFetch(uColour, p, 0);
    fragColour = vec4(layer.rgb + (1.0 - layer.a) * uBackground, 1.0);
}
