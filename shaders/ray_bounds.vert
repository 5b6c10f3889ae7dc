#version 450 core
// SPDX-License-Identifier: MIT
// Ray bounds for the raycaster (issue 20): the faces between the bricks the march must sample
// and those it skips (empty or transparent blocks), one quad per face, pulled from the SSBO by
// gl_VertexID. A face is its lattice point (block coordinates relative to the page table's
// first block, 10 bits each) and the axis it is normal to (2 bits): the same integer corner
// gives the same float vertex in every quad that shares it, so the mesh has no cracks.
layout(std430, binding = 0) readonly buffer Faces { uint face[]; };
uniform mat4 uViewProj;
uniform vec3 uLatticeOrigin;  // block (0, 0, 0)'s corner, frame-relative world units
uniform float uBlockSize;     // 8 voxels, world units
out vec3 vPos;

void main() {
    uint f = face[gl_VertexID / 6];
    int corner = gl_VertexID % 6;
    ivec3 p = ivec3(f & 1023u, (f >> 10) & 1023u, (f >> 20) & 1023u);
    int axis = int(f >> 30);
    ivec3 u = axis == 0 ? ivec3(0, 1, 0) : axis == 1 ? ivec3(0, 0, 1) : ivec3(1, 0, 0);
    ivec3 v = axis == 0 ? ivec3(0, 0, 1) : axis == 1 ? ivec3(1, 0, 0) : ivec3(0, 1, 0);
    // Two triangles: (0, 0) (1, 0) (1, 1), (0, 0) (1, 1) (0, 1).
    int a = (corner == 1 || corner == 2 || corner == 4) ? 1 : 0;
    int b = (corner == 2 || corner == 4 || corner == 5) ? 1 : 0;
    vPos = uLatticeOrigin + vec3(p + a * u + b * v) * uBlockSize;
    gl_Position = uViewProj * vec4(vPos, 1.0);
}
