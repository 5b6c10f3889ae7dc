#version 450 core
// SPDX-License-Identifier: MIT
// The illustrative raycaster of the first paper (section 4.2-4.3): front-to-back compositing
// over the brick atlas, colour from the normalised density, opacity by the range of emphasis
// (eq. 3) corrected for the ray step, Phong or Gooch shading with n = -grad(rho_hat), and
// silhouettes inside the range of emphasis. Issue 20 (PLUME_PREINT): segments between samples
// from the pre-integration table, silhouettes continuous inside a segment (refined near an edge),
// optional jitter, transparent bricks and 4^3 parts of bricks skipped. World coordinates are relative to the grid frame's
// origin, so large offsets never reach float. render/src/ReferenceRaycaster.cpp is the same
// algorithm in double precision: keep them in step.
in vec2 vNdc;
layout(location = 0) out vec4 fragColour;
// The volume's first-hit depth (window depth where the accumulated opacity first reaches
// uFirstHitAlpha; else the geometry layer's depth, else 1): what the image-space silhouettes of
// compose.frag run over in volume mode.
layout(location = 1) out float firstHit;

uniform mat4 uInvViewProj;
uniform vec3 uEye;
uniform usampler3D uPage;       // 0: empty block, else the brick's place in the atlas and part mask
uniform sampler3D uDensity;     // atlas of 9^3 bricks, raw density
uniform sampler3D uGradient;    // same layout, d rho / dx (world units), when baked
uniform sampler2D uColourMap;   // 256 x 1
// Compiled in variants (render/src/VolumeRenderer.cpp defines PLUME_SHADED, PLUME_GRADIENT and
// PLUME_AO as 0 or 1 after the #version line): llvmpipe runs a fragment shader on SIMD groups
// and pays for the code behind a uniform `if` even when it is false, so the unshaded picture
// cost 3x what it needs (tools/bench/bench_sampling.cpp, PLUME_BENCH_DISSECT=1).
uniform ivec3 uBlockLo;
uniform ivec3 uPageDim;
uniform vec3 uAtlasSize;
uniform float uVoxel;           // h
uniform vec3 uBoxLo;            // the active blocks' bounds (frame-relative world units)
uniform vec3 uBoxHi;
uniform float uInvReference;    // 1 / the density normalisation
uniform vec4 uEmphasis;         // rhoMin, rhoMax, alpha1, alpha2
uniform int uShading;           // 0 none, 1 Phong, 2 Gooch
uniform bool uSilhouettes;
uniform float uSilhouetteThreshold;
uniform float uStepVoxels;      // ray step in voxels; opacity is meant for 1 voxel
uniform float uOpacitySteps;    // the step in the voxels opacity is meant for (a preview's: finer)
uniform bool uSkipEmpty;
uniform vec3 uBackground;
uniform vec3 uLight;            // unit vector towards the light
// Geometry drawn first (render/include/plume/render/GeometryLayer.h): the ray stops at its depth
// and its premultiplied colour is blended behind what the ray accumulated (paper 1, section 4.4).
uniform bool uHasLayer;
uniform mat4 uViewProj;
uniform float uFirstHitAlpha;
uniform sampler2D uLayerColour;
uniform sampler2D uLayerDepth;  // window depth, 1 where no geometry

// Ambient occlusion (issue 8, kernels/Occlusion.h), when the scene enables it: the AO grid as
// bricks of its own (same layout as the density's), A in [0, 1]; it darkens the sample's colour.
uniform bool uHasAo;
uniform usampler3D uAoPage;
uniform sampler3D uAo;
uniform ivec3 uAoBlockLo;
uniform ivec3 uAoPageDim;
uniform vec3 uAoAtlasSize;
uniform float uAoVoxel;         // the AO voxel (2h)
uniform vec3 uAoShift;          // AO voxel (0, 0, 0)'s centre, frame-relative
uniform float uAoStrength;

const int kBrick = 9;
// A page entry (render/src/BrickParts.h): its brick's place in the atlas plus one, (x + 1) |
// (y + 1) << 8 | (z + 1) << 16 in bricks (so the march needs no integer division, which llvmpipe
// does lane by lane, and a present brick's entry is never 0), and in the high byte the mask of
// the brick's 4^3 parts that map to (almost) no opacity under the current colour map and emphasis
// (bit px | py << 1 | pz << 2): the march skips those parts, and the whole brick when all eight
// are, like empty blocks.
const uint kPlaceMask = 0x00ffffffu;
const uint kAnyPart = 0x01000000u;   // entries at or above: some part transparent
const uint kAllParts = 0xff000000u;  // entries at or above: the whole brick

// PLUME_SILHOUETTES (pre-integrated variants only): the continuous silhouette test is compiled in.
// Pre-integrated classification (issue 20, Engel et al. 2001): the segment integral between the
// front and back sample's normalised density, premultiplied colour and opacity, for this step.
uniform sampler2D uPreint;
uniform float uPreintN;         // entries per axis
// Jittered ray starts: a per-pixel offset in [0, 1) of the sample lattice (the R2 sequence over
// the pixel grid in 32-bit fixed point: exact on every device and in the CPU reference), the same
// every frame. Off: 0.5, samples at the centres of the steps.
uniform bool uJitter;
// Ray bounds (render/src/RayBounds.h), with skipping: the ray's first entry into and last exit
// from the bricks the march samples, as (t, -t) from the eye; (3e38, 3e38) where it meets none.
uniform bool uHasBounds;
uniform sampler2D uRayBounds;

// Eq. 3 with its continuous limits at rhoMin = 0 and rhoMax = 1 (see render/src/Emphasis.cpp).
float emphasisAlpha(float rho) {
    if (!(rho > 0.0)) return 0.0;
    rho = min(rho, 1.0);
    float lo = clamp(uEmphasis.x, 0.0, 1.0), hi = clamp(uEmphasis.y, lo, 1.0);
    float a1 = uEmphasis.z, a2 = uEmphasis.w, a;
    if (rho > lo && rho < hi) a = rho * a1;
    else if (rho <= lo) { float t = rho / lo; a = rho * ((1.0 - t) * a2 + t * a1); }
    else if (hi < 1.0) { float t = (rho - hi) / (1.0 - hi); a = rho * ((1.0 - t) * a1 + t * a2); }
    else a = rho * a1;
    return clamp(a, 0.0, 1.0);
}

float rayOffset() {
    if (!uJitter) return 0.5;
    uvec2 px = uvec2(gl_FragCoord.xy);
    uint h = px.x * 3242174889u + px.y * 2447445414u;
    return float(h >> 8) * (1.0 / 16777216.0);
}

// Shading as an affine map of the sample's colour, c' = c * k + s, so that it applies to a
// pre-integrated (premultiplied) segment colour as C * k + A * s. `strength`: |grad rho_hat| per
// voxel. Issue 20: Phong's diffuse term wraps (0.5 (1 + n . l), one-sided) instead of |n . l|,
// whose zero at the terminator drew a dark seam along the droplets' axis; Gooch keeps the colour
// map (k from 0.55 to 1, small cool/warm tints) instead of replacing it with blue and yellow; both
// fade out where the gradient vanishes (the density's ridges, where the normal flips).
// `halfway`: normalize(uLight - dir), once per ray. The specular power 24 by multiplications
// (llvmpipe's pow is an exp2 and a log2 on every sample).
void shadingTerms(vec3 nrm, vec3 halfway, float strength, out vec3 k, out vec3 s) {
    k = vec3(1.0), s = vec3(0.0);
    float w = 0.5 * (1.0 + dot(nrm, uLight));
    if (uShading == 1) {
        float x = max(dot(nrm, halfway), 0.0), x2 = x * x, x4 = x2 * x2, x8 = x4 * x4;
        float spec = x8 * x8 * x8;
        k = vec3(0.35 + 0.65 * w), s = vec3(0.25 * spec);
    } else if (uShading == 2) {
        k = vec3(mix(0.55, 1.0, w)), s = mix(vec3(0.0, 0.0, 0.12), vec3(0.1, 0.08, 0.0), w);
    }
    float fade = smoothstep(0.0, 0.02, strength);
    k = mix(vec3(1.0), k, fade), s *= fade;
}

// Pre-integrated silhouettes: where along the segment (s in [0, 1], front to back) the
// silhouette condition first holds, with the density and n . v linear between the samples:
// rho inside the range of emphasis and |n . v| below the threshold. -1: nowhere. Stopping the ray
// there rather than at a sample makes the edge continuous in depth: no rings of the ray step.
// A segment whose linear model comes near the condition (silhouetteCandidate: the curvature
// between two samples can hide a grazing edge) is redone in uRefine parts with real samples
// (in the march loop). render/src/VolumeTransfer.cpp has the same two functions.
uniform int uRefine;            // Scene::silhouetteRefine: parts a candidate segment is tested in
vec2 openInterval(float f0, float f1, float lo, float hi) {  // {s : lo < f0 + s (f1 - f0) < hi}
    float df = f1 - f0;
    if (abs(df) < 1e-12) return (f0 > lo && f0 < hi) ? vec2(0.0, 1.0) : vec2(1.0, 0.0);
    float a = (lo - f0) / df, b = (hi - f0) / df;
    return vec2(min(a, b), max(a, b));
}
float silhouetteStart(float rhoF, float rhoB, float dotF, float dotB) {
    vec2 r = openInterval(rhoF, rhoB, uEmphasis.x, uEmphasis.y);
    vec2 d = openInterval(dotF, dotB, -uSilhouetteThreshold, uSilhouetteThreshold);
    float start = max(max(r.x, d.x), 0.0), end = min(min(r.y, d.y), 1.0);
    return start < end ? start : -1.0;
}
bool silhouetteCandidate(float rhoF, float rhoB, float dotF, float dotB) {
    float mr = 0.5 * abs(rhoB - rhoF) + 0.02, md = 0.5 * abs(dotB - dotF) + 0.1;
    return min(rhoF, rhoB) - mr < uEmphasis.y && max(rhoF, rhoB) + mr > uEmphasis.x &&
           min(dotF, dotB) - md < uSilhouetteThreshold && max(dotF, dotB) + md > -uSilhouetteThreshold;
}

// The page entry of the block containing voxel-space point u (0: empty or outside; the high bit:
// transparent).
uint pageAt(vec3 u, out vec3 blockCorner) {
    vec3 b = floor(u / 8.0);
    blockCorner = b * 8.0;
    ivec3 c = ivec3(b) - uBlockLo;
    if (any(lessThan(c, ivec3(0))) || any(greaterThanEqual(c, uPageDim))) return 0u;
    return texelFetch(uPage, c, 0).r;
}

ivec3 atlasBrick(uint entry) {  // the place plus one
    return ivec3(entry & 255u, (entry >> 8) & 255u, (entry >> 16) & 255u);
}

vec3 atlasCoord(uint entry, vec3 local) {  // texel centres, less the place's one brick
    return (vec3(atlasBrick(entry) * kBrick) + local + (0.5 - float(kBrick))) / uAtlasSize;
}

float densityAt(vec3 u) {  // raw density, trilinear, 0 in empty blocks
    vec3 corner;
    uint slot = pageAt(u, corner) & kPlaceMask;
    if (slot == 0u) return 0.0;
    return texture(uDensity, atlasCoord(slot, u - corner)).r;
}

vec3 gradientAt(vec3 u, vec3 atlas) {  // d rho / dx, world units; `atlas`: u's atlas coordinate
#if PLUME_GRADIENT
    return texture(uGradient, atlas).rgb;
#else
    // No gradient baked: central differences of the density, one voxel apart.
    vec3 g;
    g.x = densityAt(u + vec3(1, 0, 0)) - densityAt(u - vec3(1, 0, 0));
    g.y = densityAt(u + vec3(0, 1, 0)) - densityAt(u - vec3(0, 1, 0));
    g.z = densityAt(u + vec3(0, 0, 1)) - densityAt(u - vec3(0, 0, 1));
    return g / (2.0 * uVoxel);
#endif
}

float occlusionAt(vec3 p) {  // A at frame-relative p, trilinear, 0 outside the AO grid
    vec3 u = (p - uAoShift) / uAoVoxel;
    vec3 b = floor(u / 8.0);
    ivec3 c = ivec3(b) - uAoBlockLo;
    if (any(lessThan(c, ivec3(0))) || any(greaterThanEqual(c, uAoPageDim))) return 0.0;
    uint entry = texelFetch(uAoPage, c, 0).r;
    if (entry == 0u) return 0.0;
    return texture(uAo, (vec3(atlasBrick(entry) * kBrick) + (u - b * 8.0) + (0.5 - float(kBrick))) / uAoAtlasSize).r;
}

vec2 intersectBox(vec3 o, vec3 d, vec3 lo, vec3 hi) {
    vec3 inv = 1.0 / d;
    vec3 t0 = (lo - o) * inv, t1 = (hi - o) * inv;
    vec3 tmin = min(t0, t1), tmax = max(t0, t1);
    return vec2(max(max(tmin.x, tmin.y), tmin.z), min(min(tmax.x, tmax.y), tmax.z));
}

void main() {
    vec4 nearP = uInvViewProj * vec4(vNdc, -1.0, 1.0);
    vec4 farP = uInvViewProj * vec4(vNdc, 1.0, 1.0);
    vec3 origin = uEye;
    vec3 dir = normalize(farP.xyz / farP.w - nearP.xyz / nearP.w);
    vec3 invDir = 1.0 / dir, halfway = normalize(uLight - dir), invAtlas = 1.0 / uAtlasSize;
    vec2 span = intersectBox(origin, dir, uBoxLo, uBoxHi);
    vec4 layer = vec4(0.0);
    if (uHasLayer) {
        ivec2 px = ivec2(gl_FragCoord.xy);
        layer = texelFetch(uLayerColour, px, 0);
        float d = texelFetch(uLayerDepth, px, 0).r;
        if (d < 1.0) {  // the ray ends where the geometry is: unproject its depth onto this ray
            vec4 w = uInvViewProj * vec4(vNdc, 2.0 * d - 1.0, 1.0);
            span.y = min(span.y, dot(w.xyz / w.w - origin, dir));
        }
    }
    vec3 colour = vec3(0.0);
    float alpha = 0.0, hitT = -1.0;
    float step = uStepVoxels * uVoxel, invStep = 1.0 / step, invVoxel = 1.0 / uVoxel;
    float j = rayOffset();
    float tFirst = -1e30;
    if (uHasBounds) {  // a margin of a 20th of a voxel for the rasterised distances' rounding
        vec2 b = texelFetch(uRayBounds, ivec2(gl_FragCoord.xy), 0).rg;
        tFirst = b.x - 0.05 * uVoxel;
        span.y = min(span.y, 0.05 * uVoxel - b.y);
    }
    if (span.y > max(span.x, 0.0)) {
        float t0 = max(span.x, 0.0);
        // Sample k sits at t0 + (k + j) * step. With bounds the march starts one sample before
        // the first sampled brick: in a skipped block, which sets the segment state as the whole
        // march would have (the same lattice, the same picture).
        float n = max(0.0, ceil((tFirst - t0) / step - j) - 1.0);
        vec3 lastCorner = vec3(1e30);
        uint lastSlot = 0u;
        // Pre-integration: the segment from the previous sample to this one. Before the box and
        // across an empty block the density is 0; after a skipped transparent brick or part it is
        // taken as 0 too (the skipped density is at most what the threshold lets through: closer
        // to 0 than to the next sample's, and no extra lookup, which llvmpipe would pay on every
        // sample, skipping or not).
        float rhoFront = 0.0;
        float dotFront = 0.0;  // n . v at the previous sample, when it had a normal
        bool dotKnown = false;
        // Silhouette refinement: the current segment's length in steps (1, or 1 / uRefine while
        // a segment near an edge is redone in parts with real samples) and the parts left.
        float len = 1.0;
        int refineLeft = 0;
        for (int guard = 0; guard < 100000; ++guard) {
            float t = t0 + (n + j) * step;
            if (t > span.y || alpha >= 0.96) break;
            vec3 p = origin + t * dir;
            vec3 u = p * invVoxel;
            // The page table is read once per block the ray enters, not once per sample.
            vec3 block = floor(u * 0.125), corner = block * 8.0;
            if (corner != lastCorner) {
                lastCorner = corner;
                ivec3 c = ivec3(block) - uBlockLo;
                lastSlot = any(lessThan(c, ivec3(0))) || any(greaterThanEqual(c, uPageDim))
                               ? 0u
                               : texelFetch(uPage, c, 0).r;
            }
            uint slot = lastSlot;
            // The cell to jump over: the block when empty or transparent whole, else the
            // sample's 4^3 part when it is transparent.
            vec3 cellLo = corner;
            float cellSize = 8.0;
            bool skip = slot == 0u;
            if (uSkipEmpty && slot >= kAnyPart) {
                if (slot >= kAllParts) {
                    skip = true;
                } else {
                    uvec3 hs = uvec3(greaterThanEqual(u - corner, vec3(4.0)));
                    skip = ((slot >> (24u + (hs.x | hs.y << 1 | hs.z << 2))) & 1u) != 0u;
                    cellLo = corner + vec3(hs) * 4.0, cellSize = 4.0;
                }
            }
            if (skip) {
                if (uSkipEmpty) {
                    // Jump to the first sample past this cell (the sample lattice stays the
                    // same, so skipping an empty block never changes the picture).
                    // (intersectBox's exit, its reciprocal hoisted out of the loop.)
                    vec3 lo = cellLo * uVoxel - p, hi = (cellLo + cellSize) * uVoxel - p;
                    vec3 tm = max(lo * invDir, hi * invDir);
                    float exitT = min(min(tm.x, tm.y), tm.z);
                    n = max(floor(n) + 1.0, ceil((t + exitT - t0) * invStep - j));
                } else {
                    n = floor(n) + 1.0;  // back on the lattice after a refined segment
                }
                len = 1.0, refineLeft = 0;
                rhoFront = 0.0;
                dotKnown = false;
                continue;
            }
            slot &= kPlaceMask;
            n += len;
            vec3 atlas = (vec3(atlasBrick(slot) * kBrick) + (u - corner) + (0.5 - float(kBrick))) * invAtlas;
            float rhoHat = clamp(texture(uDensity, atlas).r * uInvReference, 0.0, 1.0);
#if PLUME_PREINT
            float rhoF = rhoFront;
            vec4 seg = texture(uPreint, (vec2(rhoF, rhoHat) * (uPreintN - 1.0) + 0.5) / uPreintN);
            float a = seg.a;
            vec3 c = seg.rgb;  // premultiplied by a
            vec3 k = vec3(1.0), sh = vec3(0.0);
            float edge = -1.0;
#if PLUME_SHADED
            vec3 g = gradientAt(u, atlas) * uInvReference;
            float gl = length(g);
            // A zero gradient has no normal: no shading, no edge.
            bool hasNormal = gl * uVoxel > 1e-6 && (uShading != 0 || uSilhouettes);
            vec3 nrm = hasNormal ? -g / gl : vec3(0.0);
            if (hasNormal) shadingTerms(nrm, halfway, gl * uVoxel, k, sh);
#if PLUME_SILHOUETTES
            float d = dot(nrm, dir), dF = dotKnown ? dotFront : d;
            if (hasNormal) {
                if (refineLeft == 0 && uRefine > 1 && silhouetteCandidate(rhoF, rhoHat, dF, d)) {
                    // Near an edge: this segment again, in uRefine parts. A loop is real control
                    // flow on llvmpipe, so only the rays near an edge pay for it.
                    n += 1.0 / float(uRefine) - 2.0;  // n is past the back sample already
                    len = 1.0 / float(uRefine), refineLeft = uRefine;
                    rhoFront = rhoF;
                    continue;
                }
                edge = silhouetteStart(rhoF, rhoHat, dF, d);
            }
            dotFront = d, dotKnown = hasNormal;
#endif
#endif
            rhoFront = rhoHat;
            float segLen = len;  // in steps
#if PLUME_SHADED && PLUME_SILHOUETTES
            // (Compiled only where refinement can happen: llvmpipe pays for a pow on every
            // sample behind an `if` that never holds.)
            if (refineLeft > 0 && --refineLeft == 0) {
                len = 1.0;
                n += 1.0 - segLen;  // the next sample a whole step on, on the lattice again
            }
            if (segLen < 1.0 && a > 0.0) {  // a part of a step: exact for a constant density
                float part = 1.0 - pow(1.0 - min(a, 0.999999), segLen);
                c *= part / a, a = part;
            }
            if (edge >= 0.0) {  // the segment's part in front of the edge, then opaque black
                float part = 1.0 - pow(1.0 - min(a, 0.999999), edge);
                c *= a > 0.0 ? part / a : 0.0, a = part;
                colour += (1.0 - alpha) * (c * k + a * sh);
                alpha = 1.0;
                if (hitT < 0.0) hitT = t - step * segLen * (1.0 - edge);
                break;
            }
#endif
            if (a <= 0.0) continue;
            c = c * k + a * sh;
#else
            float a = emphasisAlpha(rhoHat);
            if (a <= 0.0) continue;
            vec3 c = texture(uColourMap, vec2(rhoHat * (255.0 / 256.0) + 0.5 / 256.0, 0.5)).rgb;
            float segLen = 1.0;
#if PLUME_SHADED
            if (uShading != 0 || uSilhouettes) {
                vec3 g = gradientAt(u, atlas) * uInvReference;
                float gl = length(g);
                if (gl * uVoxel > 1e-6) {  // a zero gradient has no normal: no shading, no edge
                    vec3 nrm = -g / gl;
                    bool inRange = rhoHat > uEmphasis.x && rhoHat < uEmphasis.y;
                    if (uSilhouettes && inRange && abs(dot(nrm, dir)) < uSilhouetteThreshold) {
                        colour += (1.0 - alpha) * vec3(0.0);
                        alpha = 1.0;
                        if (hitT < 0.0) hitT = t;
                        break;
                    }
                    vec3 k, sh;
                    shadingTerms(nrm, halfway, gl * uVoxel, k, sh);
                    c = c * k + sh;
                }
            }
#endif
#endif
#if PLUME_AO
            if (uHasAo) c *= 1.0 - uAoStrength * occlusionAt(p);
#endif
            float before = alpha;
#if PLUME_PREINT
            colour += (1.0 - alpha) * c;
#else
            if (uOpacitySteps != 1.0) a = 1.0 - exp2(log2(1.0 - min(a, 0.999999)) * uOpacitySteps);
            colour += (1.0 - alpha) * a * c;
#endif
            alpha += (1.0 - alpha) * a;
            // Between samples by the opacity gained, so the depth has no terraces of the ray step
            // (a Laplacian would draw each terrace as a contour line).
            if (hitT < 0.0 && alpha >= uFirstHitAlpha)
                hitT = t - step * segLen * clamp((alpha - uFirstHitAlpha) / max(alpha - before, 1e-6), 0.0, 1.0);
        }
    }
    if (hitT >= 0.0) {
        vec4 c = uViewProj * vec4(origin + hitT * dir, 1.0);
        firstHit = clamp(0.5 * c.z / c.w + 0.5, 0.0, 1.0);
    } else {
        firstHit = uHasLayer ? texelFetch(uLayerDepth, ivec2(gl_FragCoord.xy), 0).r : 1.0;
    }
    if (uHasLayer) fragColour = vec4(colour + (1.0 - alpha) * (layer.rgb + (1.0 - layer.a) * uBackground), 1.0);
    else fragColour = vec4(colour + (1.0 - alpha) * uBackground, 1.0);
}
