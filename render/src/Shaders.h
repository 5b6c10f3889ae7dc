// SPDX-License-Identifier: MIT
// The GLSL sources of shaders/, compiled into the library (see render/CMakeLists.txt).
#pragma once

namespace plume::render::shaders {
extern const char* const fullscreenVert;
extern const char* const volumeFrag;
extern const char* const arrowVert;
extern const char* const arrowFrag;
}  // namespace plume::render::shaders
