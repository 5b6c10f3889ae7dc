// SPDX-License-Identifier: MIT
// Private: one function per demo model. `options.particles` and `options.steps` are already
// resolved to non-zero values by generate().
#pragma once
#include "plume/demo/Demo.h"

namespace plume::demo {

SeedRegion generateKarman(const DemoOptions& options, const FrameSink& sink);
SeedRegion generateJet(const DemoOptions& options, const FrameSink& sink);
SeedRegion generateDamBreak(const DemoOptions& options, const FrameSink& sink);
SeedRegion generateSynthetic(const DemoOptions& options, const FrameSink& sink);

}  // namespace plume::demo
