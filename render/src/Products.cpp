// SPDX-License-Identifier: MIT
#include "plume/render/Products.h"

namespace plume::render {

cache::StepBakerOptions bakerOptions(const Scene& scene, const ingest::BakePlan& plan, kernels::Backend backend) {
    cache::StepBakerOptions o;
    o.gradient = scene.needsGradient();
    o.backend = backend;
    o.density = scene.needsDensity();
    o.particles = scene.particleRequest();
    o.occlusion = scene.occlusionRequest(plan.radius, plan.k);
    return o;
}

}  // namespace plume::render
