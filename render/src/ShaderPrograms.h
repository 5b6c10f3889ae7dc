// SPDX-License-Identifier: MIT
// Every GL program the renderer links, as the sources it hands to the driver: the one list the
// renderers build from and the shader validation test (tests/render/shader_validation_test.cpp)
// runs glslangValidator over, so a variant compiled here is a variant checked there. No GL here.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace plume::render::shaders {

struct ProgramSource {
    std::string name;      ///< "volume[shaded,gradient]", "arrow", ...: for messages and test names
    std::string vertex;    ///< complete stage source, any variant preamble included
    std::string fragment;  ///< likewise
    std::string vertexFile, fragmentFile;  ///< the files in shaders/ they come from
};

/// Key of a raycaster variant (shaders/volume.frag): the gradient counts only when shaded;
/// `preintegrated`: segments from the pre-integration table (issue 20) instead of point samples;
/// `silhouettes` counts only when shaded and pre-integrated (the continuous silhouette test).
unsigned volumeVariantKey(bool shaded, bool gradient, bool ao, bool preintegrated = false,
                          bool silhouettes = false) noexcept;
/// Every key volumeVariantKey() can return, i.e. every variant the raycaster may compile.
std::vector<unsigned> volumeVariantKeys();
/// The raycaster variant `key`: volume.frag with PLUME_SHADED, PLUME_GRADIENT, PLUME_AO,
/// PLUME_PREINT and PLUME_SILHOUETTES defined as 0 or 1 after its #version line.
ProgramSource volumeProgram(unsigned key);
/// A fixed program by name: "arrow", "compose", "spheres", "sprites", "points". Throws
/// plume::Error for another name.
ProgramSource program(std::string_view name);
/// Every program: the fixed ones and every raycaster variant.
std::vector<ProgramSource> everyProgram();

}  // namespace plume::render::shaders
