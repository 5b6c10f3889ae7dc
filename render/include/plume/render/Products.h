// SPDX-License-Identifier: MIT
// What a scene asks the bake for: one mapping from the scene to the products of each step, used
// by `plume render`, `plume view` and the tests that check that skipped work is skipped.
#pragma once
#include "plume/cache/ProductRequest.h"
#include "plume/ingest/BakePlan.h"
#include "plume/render/Scene.h"

namespace plume::render {

/// The density only in volume mode, in the compact form of `bricks` (nothing: the vdb form); its
/// gradient only in the vdb form when the volume is shaded or has silhouettes (bricks are shaded
/// from central differences); the particles (and only their drawn attributes) only in the
/// particle modes; ambient occlusion only when the scene enables it; trajectory arrows only when
/// it draws them.
cache::ProductRequest productsFor(const Scene& scene, const ingest::BakePlan& plan,
                                  std::optional<cache::TexelFormat> bricks = std::nullopt);

}  // namespace plume::render
