// SPDX-License-Identifier: MIT
// Every GL program the renderer links, as the sources it hands to the driver and the uniforms it
// sets: the one list the renderers build from (gl::Program, Gl.h) and the shader validation test
// (tests/render/shader_validation_test.cpp) runs glslangValidator over, so a variant compiled
// here is a variant checked there. No GL here.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace plume::render::shaders {

/// A uniform the renderer sets. gl::Program refuses a program whose shader lacks a declared
/// uniform (a misspelling, or a uniform the shader no longer has) unless it is `optional`: one
/// that this variant compiles out (the GLSL compiler drops uniforms the code does not use).
struct Uniform {
    std::string name;
    bool optional = false;
};

struct ProgramSource {
    std::string name;      ///< "volume_shaded_gradient", "arrow", ...: for messages and test names
    std::string vertex;    ///< complete stage source, any variant preamble and #include resolved
    std::string fragment;  ///< likewise
    std::string vertexFile, fragmentFile;  ///< the files in shaders/ they come from
    std::vector<std::string> includes;     ///< the files in shaders/ they #include
    std::vector<Uniform> uniforms;         ///< every uniform the renderer sets on this program
};

/// Key of a raycaster variant (shaders/volume.frag): the gradient counts only when shaded;
/// `preintegrated`: segments from the pre-integration table (issue 20) instead of point samples;
/// `silhouettes` counts only when shaded and pre-integrated (the continuous silhouette test).
unsigned volumeVariantKey(bool shaded, bool gradient, bool ao, bool preintegrated = false,
                          bool silhouettes = false) noexcept;
/// Every key volumeVariantKey() can return, i.e. every variant the raycaster may compile.
std::vector<unsigned> volumeVariantKeys();
/// The raycaster variant `key`: volume.frag with PLUME_SHADED, PLUME_GRADIENT, PLUME_AO,
/// PLUME_PREINT and PLUME_SILHOUETTES defined as 0 or 1 after its #version line; the uniforms a
/// variant compiles out are optional in it.
ProgramSource volumeProgram(unsigned key);
/// A fixed program by name: "arrow", "compose", "spheres", "sprites", "points",
/// "ray_bounds". Throws
/// plume::Error for another name.
ProgramSource program(std::string_view name);
/// Every program: the fixed ones and every raycaster variant.
std::vector<ProgramSource> everyProgram();

/// The include step: each line `#include "NAME"` of `source` (from shaders/`file`) replaced by
/// the embedded shaders/NAME (one of includableFiles()), between #line directives so that
/// compiler messages keep the including file's line numbers (the included text is source string
/// 1 + its index in includableFiles()). Includes nest; `included`, when given, collects the
/// names. Throws plume::Error naming `file`, the line and NAME for an unknown NAME or a cycle.
std::string resolveIncludes(std::string_view source, std::string_view file,
                            std::vector<std::string>* included = nullptr);
/// The shaders/ files that #include may name.
std::vector<std::string> includableFiles();

}  // namespace plume::render::shaders
