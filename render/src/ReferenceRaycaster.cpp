// SPDX-License-Identifier: MIT
// shaders/volume.frag in double precision on the CPU, sample for sample: the tests hold the GPU
// path to this. Same sample lattice, same eq. 3, same shading and silhouettes.
#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>

#include "BrickVolume.h"
#include "plume/Error.h"
#include "plume/render/ColourMap.h"
#include "plume/render/VolumeRenderer.h"

namespace plume::render {

namespace {

glm::dvec2 intersectBox(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo, const glm::dvec3& hi) {
    const glm::dvec3 inv = 1.0 / d;
    const glm::dvec3 t0 = (lo - o) * inv, t1 = (hi - o) * inv;
    const glm::dvec3 tmin = glm::min(t0, t1), tmax = glm::max(t0, t1);
    return {std::max({tmin.x, tmin.y, tmin.z}), std::min({tmax.x, tmax.y, tmax.z})};
}

}  // namespace

Image renderReference(const cache::BakedStep& baked, const Scene& scene, int width, int height, double densityReference,
                      const GeometryLayerPixels* layer) {
    if (layer && (layer->width != width || layer->height != height ||
                  layer->rgba.size() != 4 * std::size_t(width) * std::size_t(height) ||
                  layer->depth.size() != std::size_t(width) * std::size_t(height)))
        throw plume::Error("the geometry layer does not match the render size");
    const BrickVolume v = buildBrickVolume(baked);
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    if (!v.empty())
        for (int a = 0; a < 3; ++a) {
            lo[a] = double(v.blockLo[std::size_t(a)]) * 8.0 * v.voxelSize;
            hi[a] = double(v.blockLo[std::size_t(a)] + v.pageDim[std::size_t(a)]) * 8.0 * v.voxelSize;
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
    const glm::dvec3 light = glm::normalize(glm::dvec3(scene.lightDirection[0], scene.lightDirection[1], scene.lightDirection[2]));
    const glm::dvec3 bg(scene.background[0], scene.background[1], scene.background[2]);
    const bool hasGradient = !v.gradient.empty();
    auto densityAt = [&](const glm::dvec3& u) { const double p[3] = {u.x, u.y, u.z}; return v.sample(p, 0); };
    // Ambient occlusion as the shader applies it (the same trilinear A between voxel centres).
    const kernels::OcclusionGrid* ao = scene.ambientOcclusion.enabled && baked.occlusion ? &*baked.occlusion : nullptr;

    Image img{width, height, std::vector<std::uint8_t>(std::size_t(width) * std::size_t(height) * 4, 255)};
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const double nx = 2.0 * (x + 0.5) / width - 1.0, ny = 2.0 * (y + 0.5) / height - 1.0;
            const glm::dvec4 a = inv * glm::dvec4(nx, ny, -1, 1), b = inv * glm::dvec4(nx, ny, 1, 1);
            const glm::dvec3 dir = glm::normalize(glm::dvec3(b) / b.w - glm::dvec3(a) / a.w);
            glm::dvec3 colour(0.0);
            double alpha = 0;
            glm::dvec2 span = v.empty() ? glm::dvec2(1, 0) : intersectBox(eye, dir, glm::dvec3(lo[0], lo[1], lo[2]), glm::dvec3(hi[0], hi[1], hi[2]));
            glm::dvec4 geometry(0.0);  // premultiplied layer colour
            if (layer) {
                const std::size_t li = std::size_t(y) * std::size_t(width) + std::size_t(x);
                for (int k = 0; k < 4; ++k) geometry[k] = layer->rgba[4 * li + std::size_t(k)] / 255.0;
                if (const double d = layer->depth[li]; d < 1.0) {
                    const glm::dvec4 w = inv * glm::dvec4(nx, ny, 2.0 * d - 1.0, 1.0);
                    span.y = std::min(span.y, glm::dot(glm::dvec3(w) / w.w - eye, dir));
                }
            }
            if (span.y > std::max(span.x, 0.0)) {
                const double t0 = std::max(span.x, 0.0);
                for (double n = 0;;) {
                    const double t = t0 + (n + 0.5) * step;
                    if (t > span.y || alpha >= 0.96) break;
                    const glm::dvec3 u = (eye + t * dir) / h;
                    const double up[3] = {u.x, u.y, u.z};
                    if (v.pageAt(up) == 0) {
                        if (scene.emptySpaceSkipping) {
                            const glm::dvec3 corner = glm::floor(u / 8.0) * 8.0;
                            const glm::dvec2 e = intersectBox(eye + t * dir, dir, corner * h, (corner + 8.0) * h);
                            n = std::max(n + 1.0, std::ceil((t + e.y - t0) / step - 0.5));
                        } else {
                            n += 1;
                        }
                        continue;
                    }
                    n += 1;
                    const double rhoHat = std::clamp(v.sample(up, 0) * invRef, 0.0, 1.0);
                    double al = emphasisAlpha(rhoHat, scene.emphasis);
                    if (al <= 0) continue;
                    const auto c3 = cm.at(rhoHat);
                    glm::dvec3 c(c3[0], c3[1], c3[2]);
                    if (scene.needsGradient()) {
                        glm::dvec3 g;
                        if (hasGradient) {
                            g = {v.sample(up, 1), v.sample(up, 2), v.sample(up, 3)};
                        } else {
                            g.x = densityAt(u + glm::dvec3(1, 0, 0)) - densityAt(u - glm::dvec3(1, 0, 0));
                            g.y = densityAt(u + glm::dvec3(0, 1, 0)) - densityAt(u - glm::dvec3(0, 1, 0));
                            g.z = densityAt(u + glm::dvec3(0, 0, 1)) - densityAt(u - glm::dvec3(0, 0, 1));
                            g /= 2.0 * h;
                        }
                        g *= invRef;
                        const double gl = glm::length(g);
                        if (gl * h > 1e-6) {
                            const glm::dvec3 nrm = -g / gl;
                            const bool inRange = rhoHat > scene.emphasis.rhoMin && rhoHat < scene.emphasis.rhoMax;
                            if (scene.silhouettes && inRange && std::abs(glm::dot(nrm, dir)) < scene.silhouetteThreshold) {
                                alpha = 1;
                                break;
                            }
                            if (scene.shading == Shading::Phong) {
                                const double diffuse = std::abs(glm::dot(nrm, light));
                                const double spec = std::pow(std::abs(glm::dot(nrm, glm::normalize(light - dir))), 24.0);
                                c = c * (0.35 + 0.65 * diffuse) + glm::dvec3(0.25 * spec);
                            } else if (scene.shading == Shading::Gooch) {
                                const double w = 0.5 * (1.0 + glm::dot(nrm, light));
                                c = glm::mix(glm::dvec3(0, 0, 0.55) + 0.25 * c, glm::dvec3(0.3, 0.3, 0) + 0.5 * c, w);
                            }
                        }
                    }
                    if (ao) {
                        const glm::dvec3 w = eye + t * dir;
                        c *= 1.0 - scene.ambientOcclusion.strength *
                                       kernels::occlusionAt(*ao, {v.origin[0] + w.x, v.origin[1] + w.y, v.origin[2] + w.z});
                    }
                    al = 1.0 - std::pow(1.0 - std::min(al, 0.999999), scene.rayStep);
                    colour += (1 - alpha) * al * c;
                    alpha += (1 - alpha) * al;
                }
            }
            const glm::dvec3 out = colour + (1 - alpha) * (glm::dvec3(geometry) + (1 - geometry.a) * bg);
            const std::size_t p = 4 * (std::size_t(height - 1 - y) * std::size_t(width) + std::size_t(x));
            for (int k = 0; k < 3; ++k)
                img.rgba[p + std::size_t(k)] = std::uint8_t(std::lround(std::clamp(out[k], 0.0, 1.0) * 255.0));
        }
    return img;
}

}  // namespace plume::render
