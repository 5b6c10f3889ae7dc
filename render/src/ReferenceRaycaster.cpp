// SPDX-License-Identifier: MIT
// shaders/volume.frag in double precision on the CPU, sample for sample: the tests hold the GPU
// path to this. Same sample lattice (jitter included), same eq. 3 or the same pre-integration
// table, same shading, silhouettes (with the same refinement) and transfer-function-aware
// skipping.
#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

#include "BrickParts.h"
#include "BrickVolume.h"
#include "VolumeTransfer.h"
#include "plume/Error.h"
#include "plume/render/ColourMap.h"
#include "plume/render/VolumeRenderer.h"

namespace plume::render {

namespace {

glm::dvec2 intersectBox(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo,
                        const glm::dvec3& hi) {
    const glm::dvec3 inv = 1.0 / d;
    const glm::dvec3 t0 = (lo - o) * inv, t1 = (hi - o) * inv;
    const glm::dvec3 tmin = glm::min(t0, t1), tmax = glm::max(t0, t1);
    return {std::max({tmin.x, tmin.y, tmin.z}), std::min({tmax.x, tmax.y, tmax.z})};
}

// The shader's rayOffset(): the R2 sequence over the pixel grid in 32-bit fixed point.
double rayOffset(int x, int y, bool jitter) {
    if (!jitter) return 0.5;
    const std::uint32_t hsh = std::uint32_t(x) * 3242174889u + std::uint32_t(y) * 2447445414u;
    return double(hsh >> 8) * (1.0 / 16777216.0);
}

struct ShadingTerms {
    glm::dvec3 k{1.0}, s{0.0};
};

// The shader's shadingTerms(): shading as c' = c k + s (wrapped Phong, colour-keeping Gooch,
// both fading out where the gradient vanishes).
ShadingTerms shadingTerms(const Scene& scene, const glm::dvec3& nrm, const glm::dvec3& dir,
                          const glm::dvec3& light, double strength) {
    ShadingTerms t;
    const double w = 0.5 * (1.0 + glm::dot(nrm, light));
    if (scene.shading == Shading::Phong) {
        const double spec =
            std::pow(std::max(glm::dot(nrm, glm::normalize(light - dir)), 0.0), 24.0);
        t.k = glm::dvec3(0.35 + 0.65 * w), t.s = glm::dvec3(0.25 * spec);
    } else if (scene.shading == Shading::Gooch) {
        t.k = glm::dvec3(glm::mix(0.55, 1.0, w)),
        t.s = glm::mix(glm::dvec3(0, 0, 0.12), glm::dvec3(0.1, 0.08, 0), w);
    }
    const double x = std::clamp(strength / 0.02, 0.0, 1.0),
                 fade = x * x * (3 - 2 * x);  // smoothstep
    t.k = glm::mix(glm::dvec3(1.0), t.k, fade), t.s *= fade;
    return t;
}

}  // namespace

Image renderReference(const cache::BakedStep& baked, const Scene& scene, int width, int height,
                      double densityReference, const GeometryLayerPixels* layer,
                      ReferenceStats* stats) {
    if (layer && (layer->width != width || layer->height != height ||
                  layer->rgba.size() != 4 * std::size_t(width) * std::size_t(height) ||
                  layer->depth.size() != std::size_t(width) * std::size_t(height)))
        throw plume::Error("the geometry layer does not match the render size");
    BrickVolume built;
    const BrickVolume& v = bricksOf(baked, built);
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    if (!v.empty())
        for (int a = 0; a < 3; ++a) {
            lo[a] = double(v.blockLo[std::size_t(a)]) * 8.0 * v.voxelSize;
            hi[a] =
                double(v.blockLo[std::size_t(a)] + v.pageDim[std::size_t(a)]) * 8.0 * v.voxelSize;
        }
    const ViewSetup view = viewFor(scene, lo, hi, v.origin.data(), double(width) / double(height));
    glm::mat4 invf;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) invf[c][r] = view.invViewProj[4 * c + r];
    const glm::dmat4 inv(invf);  // the shader gets the float matrix: use the same one
    const glm::dvec3 eye(float(view.eye[0]), float(view.eye[1]), float(view.eye[2]));
    const ColourMap& cm = colourMap(scene.colourMap);
    const double ref = scene.densityReference.value_or(densityReference);
    const double invRef = ref > 0 && std::isfinite(ref) ? 1.0 / ref : 0.0;
    const double h = v.voxelSize, step = scene.rayStep * h;
    // As the shader's uOpacitySteps: a preview's samples as opaque as over the exact voxels.
    const double opacitySteps = scene.rayStep * (v.opacityVoxel > 0 ? h / v.opacityVoxel : 1.0);
    const glm::dvec3 light = glm::normalize(
        glm::dvec3(scene.lightDirection[0], scene.lightDirection[1], scene.lightDirection[2]));
    const glm::dvec3 bg(scene.background[0], scene.background[1], scene.background[2]);
    const bool hasGradient = !v.gradient.empty();
    auto densityAt = [&](const glm::dvec3& u) {
        const double p[3] = {u.x, u.y, u.z};
        return v.sample(p, 0);
    };
    // Ambient occlusion as the shader applies it (the same trilinear A between voxel centres).
    const kernels::OcclusionGrid* ao =
        scene.ambientOcclusion.enabled && baked.occlusion ? &*baked.occlusion : nullptr;
    // Pre-integration and transfer-function-aware skipping as the GPU path builds them.
    std::optional<PreintegrationTable> preint;
    if (scene.preintegration) preint = buildPreintegrationTable(cm, scene.emphasis, opacitySteps);
    const PreintegrationTable* table = preint ? &*preint : nullptr;
    // Per brick slot, its transparent 4^3 parts (0xff: the whole brick), as the page entries.
    const std::vector<std::uint8_t> masks =
        scene.emptySpaceSkipping
            ? transparentParts(brickPartRanges(v), scene.emphasis, invRef, scene.skipOpacity)
            : std::vector<std::uint8_t>{};
    if (stats) *stats = {};
    // The shader's gradientAt(): the baked gradient, else central differences; d rho_hat / dx.
    auto gradientAt = [&](const glm::dvec3& u) {
        const double up[3] = {u.x, u.y, u.z};
        glm::dvec3 g;
        if (hasGradient) {
            g = {v.sample(up, 1), v.sample(up, 2), v.sample(up, 3)};
        } else {
            g.x = densityAt(u + glm::dvec3(1, 0, 0)) - densityAt(u - glm::dvec3(1, 0, 0));
            g.y = densityAt(u + glm::dvec3(0, 1, 0)) - densityAt(u - glm::dvec3(0, 1, 0));
            g.z = densityAt(u + glm::dvec3(0, 0, 1)) - densityAt(u - glm::dvec3(0, 0, 1));
            g /= 2.0 * h;
        }
        return g * invRef;
    };
    if (stats)
        for (std::uint8_t m : masks) {
            if (m == 0xff)
                ++stats->transparentBricks;
            else
                for (unsigned b = m; b; b &= b - 1) ++stats->transparentParts;
        }

    Image img{width, height,
              std::vector<std::uint8_t>(std::size_t(width) * std::size_t(height) * 4, 255)};
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const double nx = 2.0 * (x + 0.5) / width - 1.0, ny = 2.0 * (y + 0.5) / height - 1.0;
            const glm::dvec4 a = inv * glm::dvec4(nx, ny, -1, 1),
                             b = inv * glm::dvec4(nx, ny, 1, 1);
            const glm::dvec3 dir = glm::normalize(glm::dvec3(b) / b.w - glm::dvec3(a) / a.w);
            glm::dvec3 colour(0.0);
            double alpha = 0;
            glm::dvec2 span = v.empty() ? glm::dvec2(1, 0)
                                        : intersectBox(eye, dir, glm::dvec3(lo[0], lo[1], lo[2]),
                                                       glm::dvec3(hi[0], hi[1], hi[2]));
            glm::dvec4 geometry(0.0);  // premultiplied layer colour
            if (layer) {
                const std::size_t li = std::size_t(y) * std::size_t(width) + std::size_t(x);
                for (int k = 0; k < 4; ++k)
                    geometry[k] = layer->rgba[4 * li + std::size_t(k)] / 255.0;
                if (const double d = layer->depth[li]; d < 1.0) {
                    const glm::dvec4 w = inv * glm::dvec4(nx, ny, 2.0 * d - 1.0, 1.0);
                    span.y = std::min(span.y, glm::dot(glm::dvec3(w) / w.w - eye, dir));
                }
            }
            if (span.y > std::max(span.x, 0.0)) {
                const double t0 = std::max(span.x, 0.0);
                const double j = rayOffset(x, y, scene.jitter);
                double rhoFront = 0, dotFront = 0;  // the segment's front sample (as the shader)
                bool dotKnown = false;
                double len = 1;  // silhouette refinement: segment length in steps, parts left
                int refineLeft = 0;
                for (double n = 0;;) {
                    const double t = t0 + (n + j) * step;
                    if (t > span.y || alpha >= 0.96) break;
                    const glm::dvec3 u = (eye + t * dir) / h;
                    const double up[3] = {u.x, u.y, u.z};
                    const std::uint32_t entry = v.pageAt(up);
                    const unsigned mask = entry != 0 && !masks.empty() ? masks[entry - 1] : 0u;
                    // The cell to jump: the block (empty, or transparent whole) or the sample's
                    // transparent part (the shader's test).
                    glm::dvec3 cellLo = glm::floor(u / 8.0) * 8.0;
                    double cellSize = 8;
                    bool clear = mask == 0xff, inPart = false;
                    if (!clear && mask != 0) {
                        const glm::dvec3 hs = glm::step(glm::dvec3(4.0), u - cellLo);
                        inPart = (mask >> (int(hs.x) | int(hs.y) << 1 | int(hs.z) << 2) & 1u) != 0;
                        if (inPart) cellLo += hs * 4.0, cellSize = 4;
                    }
                    if (entry == 0 || clear || inPart) {
                        if (scene.emptySpaceSkipping) {
                            const glm::dvec2 e = intersectBox(eye + t * dir, dir, cellLo * h,
                                                              (cellLo + cellSize) * h);
                            n = std::max(std::floor(n) + 1.0, std::ceil((t + e.y - t0) / step - j));
                            if (stats && clear) ++stats->transparentJumps;
                            if (stats && inPart) ++stats->partJumps;
                        } else {
                            n = std::floor(n) + 1;
                        }
                        rhoFront = 0, dotKnown = false;  // after any skip: 0, as the shader
                        len = 1, refineLeft = 0;
                        continue;
                    }
                    n += len;
                    if (stats) ++stats->samples;
                    const double rhoHat = std::clamp(v.sample(up, 0) * invRef, 0.0, 1.0);
                    glm::dvec3 g(0.0);
                    if (scene.needsGradient()) g = gradientAt(u);
                    const double gl = glm::length(g);
                    const bool hasNormal = scene.needsGradient() && gl * h > 1e-6;
                    const glm::dvec3 nrm = hasNormal ? -g / gl : glm::dvec3(0.0);
                    const ShadingTerms st =
                        hasNormal ? shadingTerms(scene, nrm, dir, light, gl * h) : ShadingTerms{};
                    double al;
                    glm::dvec3 c;  // premultiplied when pre-integrated
                    if (table) {
                        const double rhoF = rhoFront;
                        const auto seg = table->at(rhoF, rhoHat);
                        al = seg[3];
                        c = {seg[0], seg[1], seg[2]};
                        double edge = -1;
                        if (scene.silhouettes && hasNormal) {
                            const double d = glm::dot(nrm, dir), dF = dotKnown ? dotFront : d;
                            const int parts = scene.silhouetteRefine;
                            if (refineLeft == 0 && parts > 1 &&
                                silhouetteCandidate(rhoF, rhoHat, dF, d, scene.emphasis,
                                                    scene.silhouetteThreshold)) {
                                n += 1.0 / parts -
                                     2.0;  // this segment again, in parts (as the shader)
                                len = 1.0 / parts, refineLeft = parts;
                                rhoFront = rhoF;
                                continue;
                            }
                            edge = silhouetteStart(rhoF, rhoHat, dF, d, scene.emphasis,
                                                   scene.silhouetteThreshold);
                        }
                        dotFront = hasNormal ? glm::dot(nrm, dir) : 0.0, dotKnown = hasNormal;
                        rhoFront = rhoHat;
                        const double segLen = len;
                        if (refineLeft > 0 && --refineLeft == 0) len = 1, n += 1.0 - segLen;
                        if (segLen < 1 && al > 0) {
                            const double part = 1 - std::pow(1 - std::min(al, 0.999999), segLen);
                            c *= part / al, al = part;
                        }
                        if (edge >= 0) {  // the part in front of the edge, then opaque black
                            const double part = 1 - std::pow(1 - std::min(al, 0.999999), edge);
                            c *= al > 0 ? part / al : 0.0, al = part;
                            colour += (1 - alpha) * (c * st.k + al * st.s);
                            alpha = 1;
                            break;
                        }
                        if (al <= 0) continue;
                        c = c * st.k + al * st.s;
                    } else {
                        al = emphasisAlpha(rhoHat, scene.emphasis);
                        if (al <= 0) continue;
                        const auto c3 = cm.at(rhoHat);
                        c = {c3[0], c3[1], c3[2]};
                        if (hasNormal) {
                            const bool inRange =
                                rhoHat > scene.emphasis.rhoMin && rhoHat < scene.emphasis.rhoMax;
                            if (scene.silhouettes && inRange &&
                                std::abs(glm::dot(nrm, dir)) < scene.silhouetteThreshold) {
                                alpha = 1;
                                break;
                            }
                            c = c * st.k + st.s;
                        }
                    }
                    if (ao) {
                        const glm::dvec3 w = eye + t * dir;
                        c *= 1.0 -
                             scene.ambientOcclusion.strength *
                                 kernels::occlusionAt(*ao, {v.origin[0] + w.x, v.origin[1] + w.y,
                                                            v.origin[2] + w.z});
                    }
                    if (table) {
                        colour += (1 - alpha) * c;
                    } else {
                        al = 1.0 - std::pow(1.0 - std::min(al, 0.999999), opacitySteps);
                        colour += (1 - alpha) * al * c;
                    }
                    alpha += (1 - alpha) * al;
                }
            }
            const glm::dvec3 out =
                colour + (1 - alpha) * (glm::dvec3(geometry) + (1 - geometry.a) * bg);
            const std::size_t p =
                4 * (std::size_t(height - 1 - y) * std::size_t(width) + std::size_t(x));
            for (int k = 0; k < 3; ++k)
                img.rgba[p + std::size_t(k)] =
                    std::uint8_t(std::lround(std::clamp(out[k], 0.0, 1.0) * 255.0));
        }
    return img;
}

}  // namespace plume::render
