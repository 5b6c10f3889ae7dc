// SPDX-License-Identifier: MIT
// The GLSL sources of shaders/, compiled into the library (see render/CMakeLists.txt).
#pragma once

namespace plume::render::shaders {
extern const char* const fullscreenVert;
extern const char* const volumeFrag;
extern const char* const arrowVert;
extern const char* const arrowFrag;
extern const char* const spheresVert;
extern const char* const spheresFrag;
extern const char* const pointsVert;
extern const char* const pointsFrag;
extern const char* const composeFrag;
extern const char* const spritesVert;
extern const char* const rayBoundsVert;
extern const char* const rayBoundsFrag;
extern const char* const spriteSizeGlsl;  ///< #include "sprite_size.glsl" (ShaderPrograms.h)
}  // namespace plume::render::shaders
