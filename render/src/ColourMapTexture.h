// SPDX-License-Identifier: MIT
// A colour map as a 256 x 1 RGBA8 texture (llvmpipe's fast texture path; 8 bits per channel is
// what the picture holds anyway), linear filtering, clamped.
#pragma once
#include <string>

#include "Gl.h"

namespace plume::render {

/// Rebuilds `texture` when `name` differs from `current` (then sets `current`). Throws
/// plume::Error for an unknown name.
void updateColourMapTexture(gl::Texture& texture, std::string& current, const std::string& name);

}  // namespace plume::render
