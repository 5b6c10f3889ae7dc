// SPDX-License-Identifier: MIT
// The C++ copy of the sprite-size rule in shaders/sprite_size.glsl (which sprites.vert and
// spheres.vert include), in the same float arithmetic: ParticleRenderer uses it to decide whether
// every glyph fits in a point sprite. tests/render/sprite_size_test.cpp runs the GLSL text on
// the GPU and holds the two to each other. No GL here.
#pragma once
#include <algorithm>

namespace plume::render {

/// Conservative sprite size in pixels for a bounding sphere of radius R at view depth w and
/// distance d from the eye, with `pixelScale` pixels per unit of (length / view depth): the
/// sphere's front at depth w - R, stretched off the view axis by 1 / cos^2 of the angle to it
/// (cos = w / d, clamped to [0.05, 1]), 2 % and 1 pixel for rasterisation.
inline float spriteSize(float R, float w, float d, float pixelScale) noexcept {
    const float c = std::clamp(w / std::max(d, 1e-30f), 0.05f, 1.0f);
    return 2.04f * R * pixelScale / (std::max(w - R, 1e-6f * w) * c * c) + 1.0f;
}

}  // namespace plume::render
