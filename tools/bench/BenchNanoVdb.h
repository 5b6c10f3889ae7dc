// SPDX-License-Identifier: MIT
// A baked step as a NanoVDB float grid's bytes (for PNanoVDB in a GLSL storage buffer). Its own
// translation unit: OpenVDB and NanoVDB headers stay out of the benchmark's.
#pragma once
#include <cstdint>
#include <vector>

#include "plume/cache/BakedStep.h"

namespace plume::bench {
std::vector<std::uint32_t> nanoVdbWords(const cache::BakedStep& step);
}
