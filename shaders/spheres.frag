#version 450 core
// SPDX-License-Identifier: MIT
// Ray-cast sphere / ellipsoid impostor: the eye ray through this fragment against the glyph
// (in unit-sphere space), exact window depth written, Phong or Gooch shading; the ambient and
// diffuse terms are darkened by the particle's ambient occlusion when one is given.
// Never nearer than the primitive: sprites sit at their bounding sphere's front, quads on its
// front plane, so the depth test may run before the shader.
layout(depth_greater) out float gl_FragDepth;
in vec3 vWorld;               // quads (spheres.vert): the fragment's point on the quad
flat in vec3 vCentre;
flat in vec4 vColour;
flat in mat3 vInvAxes;
out vec4 fragColour;

uniform mat4 uViewProj;
uniform vec3 uEye;
uniform vec3 uLight;   // unit, towards the light
uniform int uShading;  // 0 none, 1 Phong, 2 Gooch
uniform bool uSprites;  // point sprites (sprites.vert): the ray from the fragment's window position
uniform vec3 uRayOrigin, uRayDx, uRayDy;  // far-plane point at window (0, 0) minus the eye, per pixel in x, y

void main() {
    vec3 dir;
    if (uSprites) {
        // The sprite bounds the glyph's bounding sphere, whose projection lies in the sprite's
        // inscribed circle: fragments outside it cannot hit (a fifth of the sprite, unshaded).
        vec2 q = gl_PointCoord * 2.0 - 1.0;
        if (dot(q, q) > 1.0) discard;
        // The eye ray through this pixel: rays are affine in window coordinates on the far plane.
        dir = normalize(uRayOrigin + gl_FragCoord.x * uRayDx + gl_FragCoord.y * uRayDy);
    } else {
        dir = normalize(vWorld - uEye);
    }
    vec3 o = vInvAxes * (uEye - vCentre), dd = vInvAxes * dir;
    float a = dot(dd, dd), b = dot(o, dd), cc = dot(o, o) - 1.0;
    float disc = b * b - a * cc;
    if (disc < 0.0) discard;
    float t = (-b - sqrt(disc)) / a;
    vec3 p = uEye + t * dir;
    vec3 n = normalize(transpose(vInvAxes) * (vInvAxes * (p - vCentre)));
    vec4 clip = uViewProj * vec4(p, 1.0);
    gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
    vec3 c = vColour.rgb;
    float open = 1.0 - vColour.a;  // 1 - ambient occlusion
    if (uShading == 1) {
        float diffuse = max(dot(n, uLight), 0.0);
        float spec = pow(max(dot(n, normalize(uLight - dir)), 0.0), 32.0);
        c = c * (0.3 + 0.7 * diffuse) * open + vec3(0.3 * spec);
    } else if (uShading == 2) {
        float w = 0.5 * (1.0 + dot(n, uLight));
        vec3 cool = vec3(0.0, 0.0, 0.55) + 0.25 * c, warm = vec3(0.3, 0.3, 0.0) + 0.5 * c;
        c = mix(cool, warm, w) * open;
    } else {
        c *= open;
    }
    fragColour = vec4(c, 1.0);
}
