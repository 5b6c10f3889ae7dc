// SPDX-License-Identifier: MIT
#include "ShaderPrograms.h"

#include "Shaders.h"
#include "plume/Error.h"

namespace plume::render::shaders {

namespace {

struct Fixed {
    const char* name;
    const char* const* vertex;
    const char* const* fragment;
    const char* vertexFile;
    const char* fragmentFile;
};

// Pointers to the embedded texts: their values are set during static initialisation elsewhere.
const Fixed kFixed[] = {
    {"arrow", &arrowVert, &arrowFrag, "arrow.vert", "arrow.frag"},
    {"compose", &fullscreenVert, &composeFrag, "fullscreen.vert", "compose.frag"},
    {"spheres", &spheresVert, &spheresFrag, "spheres.vert", "spheres.frag"},
    {"sprites", &spritesVert, &spheresFrag, "sprites.vert", "spheres.frag"},
    {"points", &pointsVert, &pointsFrag, "points.vert", "points.frag"},
};

constexpr unsigned kShaded = 1u, kGradient = 2u, kAo = 4u, kPreint = 8u, kSilhouettes = 16u;

}  // namespace

unsigned volumeVariantKey(bool shaded, bool gradient, bool ao, bool preintegrated, bool silhouettes) noexcept {
    return (shaded ? kShaded : 0u) | (shaded && gradient ? kGradient : 0u) | (ao ? kAo : 0u) |
           (preintegrated ? kPreint : 0u) | (shaded && preintegrated && silhouettes ? kSilhouettes : 0u);
}

std::vector<unsigned> volumeVariantKeys() {
    std::vector<unsigned> keys;
    for (unsigned k = 0; k < 32; ++k)
        if (volumeVariantKey(k & kShaded, k & kGradient, k & kAo, k & kPreint, k & kSilhouettes) == k) keys.push_back(k);
    return keys;
}

ProgramSource volumeProgram(unsigned key) {
    std::string source = volumeFrag;
    const std::size_t line = source.find('\n') + 1;  // after #version
    auto define = [&](const char* name, unsigned bit) {
        return std::string("#define ") + name + ((key & bit) ? " 1\n" : " 0\n");
    };
    source.insert(line, define("PLUME_SHADED", kShaded) + define("PLUME_GRADIENT", kGradient) +
                            define("PLUME_AO", kAo) + define("PLUME_PREINT", kPreint) +
                            define("PLUME_SILHOUETTES", kSilhouettes));
    std::string name = "volume";
    if (key & kShaded) name += "_shaded";
    if (key & kGradient) name += "_gradient";
    if (key & kAo) name += "_ao";
    if (key & kPreint) name += "_preint";
    if (key & kSilhouettes) name += "_silhouettes";
    return {name, fullscreenVert, source, "fullscreen.vert", "volume.frag"};
}

ProgramSource program(std::string_view name) {
    for (const Fixed& f : kFixed)
        if (name == f.name) return {f.name, *f.vertex, *f.fragment, f.vertexFile, f.fragmentFile};
    throw plume::Error("no shader program named '" + std::string(name) + "'");
}

std::vector<ProgramSource> everyProgram() {
    std::vector<ProgramSource> all;
    for (const Fixed& f : kFixed) all.push_back(program(f.name));
    for (unsigned key : volumeVariantKeys()) all.push_back(volumeProgram(key));
    return all;
}

}  // namespace plume::render::shaders
