// SPDX-License-Identifier: MIT
// The sprite-size rule, included by sprites.vert and spheres.vert (render/src/ShaderPrograms.cpp
// resolves the #include). Its C++ copy is spriteSize() in render/src/SpriteSize.h, which
// ParticleRenderer uses to decide whether every glyph fits in a point sprite;
// tests/render/sprite_size_test.cpp runs this text on the GPU against it.
//
// Conservative sprite size in pixels for a bounding sphere of radius R at view depth w and
// distance d from the eye: its front at depth w - R, stretched off the view axis by 1 / cos^2 of
// the angle to it (cos = w / d), 2 % and 1 pixel for rasterisation. `pixelScale`: pixels per unit
// of (length / view depth), proj[1][1] * height / 2.
float spriteSize(float R, float w, float d, float pixelScale) {
    float c = clamp(w / max(d, 1e-30), 0.05, 1.0);
    return 2.04 * R * pixelScale / (max(w - R, 1e-6 * w) * c * c) + 1.0;
}
