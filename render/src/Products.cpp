// SPDX-License-Identifier: MIT
#include "plume/render/Products.h"

namespace plume::render {

cache::ProductRequest productsFor(const Scene& scene, const ingest::BakePlan& plan,
                                  std::optional<cache::TexelFormat> bricks) {
    cache::ProductRequest r;
    r.density = scene.needsDensity();
    r.bricks = bricks;
    r.gradient = scene.needsGradient() && !bricks;  // bricks are shaded from central differences
    r.particles = scene.particleRequest();
    r.occlusion = scene.occlusionRequest(plan.radius, plan.k);
    if (scene.arrows.enabled) r.arrows = arrowParams(scene.arrows, plan.radius);
    return r;
}

}  // namespace plume::render
