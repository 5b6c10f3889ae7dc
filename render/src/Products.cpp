// SPDX-License-Identifier: MIT
#include "plume/render/Products.h"

namespace plume::render {

cache::ProductRequest productsFor(const Scene& scene, const ingest::BakePlan& plan) {
    cache::ProductRequest r;
    r.density = scene.needsDensity();
    r.gradient = scene.needsGradient();
    r.particles = scene.particleRequest();
    r.occlusion = scene.occlusionRequest(plan.radius, plan.k);
    if (scene.arrows.enabled) r.arrows = arrowParams(scene.arrows, plan.radius);
    return r;
}

}  // namespace plume::render
