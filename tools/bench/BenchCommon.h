// SPDX-License-Identifier: MIT
// What the benchmark drivers share: a baked demo step (and BenchProcess.h's process figures).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "BenchProcess.h"
#include "plume/cache/BakedStep.h"
#include "plume/demo/Demo.h"
#include "plume/kernels/Bake.h"

namespace plume::bench {

/// The last of `steps` frames of demo `name`, baked at k neighbours, voxel r/4, frame origin 0.
inline cache::BakedStep bakeDemoLastFrame(const std::string& name, std::size_t steps, double k,
                                          bool gradient) {
    std::vector<float> xyz;
    demo::DemoOptions o;
    o.steps = steps;
    const demo::SeedRegion seed = demo::generate(
        name, o, [&](const demo::Frame& f) { xyz.assign(f.xyz.begin(), f.xyz.end()); });
    const double r = kernels::kernelRadius(seed.volume, xyz.size() / 3, k);
    kernels::BakeOutcome b = kernels::bake(kernels::Backend::Auto, xyz, {r, r / 4, gradient});
    cache::BakedStep s;
    s.blocks = std::move(b.blocks);
    s.frame = {{0, 0, 0}, r / 4};
    s.hasGradient = gradient;
    s.meta.maxDensity = s.blocks.maxDensity;
    s.meta.particles = xyz.size() / 3;
    s.meta.radius = r;
    s.meta.voxelSize = r / 4;
    return s;
}

}  // namespace plume::bench
