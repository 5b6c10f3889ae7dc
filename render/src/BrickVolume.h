// SPDX-License-Identifier: MIT
// The bricks the renderer uploads: the cache's BrickVolume (plume/cache/BrickVolume.h), built
// from a step's blocks, or the step's own compact playback form when it holds one.
#pragma once
#include "plume/cache/BakedStep.h"
#include "plume/cache/BrickVolume.h"

namespace plume::render {

using cache::BrickVolume;

/// Float32 bricks of the step's blocks (its density, and gradient when it has one).
inline BrickVolume buildBrickVolume(const cache::BakedStep& step) {
    return cache::buildBrickVolume(step.blocks, step.frame);
}

/// The step's bricks: its compact form when it holds one (no copy), else built into `scratch`.
inline const BrickVolume& bricksOf(const cache::BakedStep& step, BrickVolume& scratch) {
    if (step.bricks) return *step.bricks;
    scratch = buildBrickVolume(step);
    return scratch;
}

}  // namespace plume::render
