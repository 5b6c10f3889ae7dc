// SPDX-License-Identifier: MIT
#include "ShaderPrograms.h"

#include <algorithm>
#include <initializer_list>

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
    std::initializer_list<const char*> uniforms;  // all required: no variants
};

// What the particle programs share (ParticleRenderer.cpp sets them in the same groups).
#define PLUME_COLOUR_UNIFORMS                                                       \
    "uViewProj", "uHasColour", "uHighlightPass", "uHighlightScale", "uColourRange", \
        "uUniformColour", "uHighlightColour", "uColourMap"
#define PLUME_GLYPH_UNIFORMS                                                               \
    "uEye", "uRadius", "uHasRadius", "uHasAxes", "uHasOcclusion", "uPixelScale", "uLight", \
        "uShading", "uSprites", "uRayOrigin", "uRayDx", "uRayDy"

// Pointers to the embedded texts: their values are set during static initialisation elsewhere.
const Fixed kFixed[] = {
    {"arrow",
     &arrowVert,
     &arrowFrag,
     "arrow.vert",
     "arrow.frag",
     {"uViewProj", "uEye", "uWindow", "uHalfWidth", "uHeadLength", "uHeadHalfWidth", "uOutline",
      "uColour", "uOutlineColour"}},
    {"compose",
     &fullscreenVert,
     &composeFrag,
     "fullscreen.vert",
     "compose.frag",
     {"uColour", "uDepth", "uComposite", "uEdges", "uThreshold", "uNear", "uFar", "uBackground",
      "uEdgeColour"}},
    {"spheres",
     &spheresVert,
     &spheresFrag,
     "spheres.vert",
     "spheres.frag",
     {PLUME_COLOUR_UNIFORMS, PLUME_GLYPH_UNIFORMS, "uHasMask", "uSpriteLimit"}},
    {"sprites",
     &spritesVert,
     &spheresFrag,
     "sprites.vert",
     "spheres.frag",
     {PLUME_COLOUR_UNIFORMS, PLUME_GLYPH_UNIFORMS, "uMaxPointSize"}},
    {"points",
     &pointsVert,
     &pointsFrag,
     "points.vert",
     "points.frag",
     {PLUME_COLOUR_UNIFORMS, "uPointSize"}},
    {"ray_bounds",
     &rayBoundsVert,
     &rayBoundsFrag,
     "ray_bounds.vert",
     "ray_bounds.frag",
     {"uViewProj", "uLatticeOrigin", "uBlockSize", "uEye"}},
};

#undef PLUME_COLOUR_UNIFORMS
#undef PLUME_GLYPH_UNIFORMS

// The files #include may name, by name.
struct Includable {
    const char* name;
    const char* const* text;
};
const Includable kIncludable[] = {
    {"sprite_size.glsl", &spriteSizeGlsl},
};

constexpr unsigned kShaded = 1u, kGradient = 2u, kAo = 4u, kPreint = 8u, kSilhouettes = 16u;

void need(ProgramSource& p, std::initializer_list<const char*> names, bool required) {
    for (const char* n : names) p.uniforms.push_back({n, !required});
}

/// The raycaster's uniforms, each required exactly in the variants whose code uses it (see the
/// #if blocks of shaders/volume.frag); VolumeRenderer.cpp sets all of them on every variant.
void volumeUniforms(ProgramSource& p, unsigned key) {
    const bool shaded = key & kShaded, gradient = key & kGradient, ao = key & kAo,
               preint = key & kPreint, silhouettes = key & kSilhouettes;
    need(p, {"uInvViewProj", "uViewProj",     "uEye",         "uPage",       "uDensity",
             "uBlockLo",     "uPageDim",      "uAtlasSize",   "uVoxel",      "uBoxLo",
             "uBoxHi",       "uInvReference", "uStepVoxels",  "uSkipEmpty",  "uJitter",
             "uBackground",  "uHasLayer",     "uLayerColour", "uLayerDepth", "uFirstHitAlpha",
             "uHasBounds",   "uRayBounds"},
         true);
    need(p, {"uColourMap"}, !preint);     // pre-integrated: the table holds the colours
    need(p, {"uOpacitySteps"}, !preint);  // pre-integrated: the table holds the opacity
    need(p, {"uGradient"}, gradient);     // else central differences of the density
    need(p, {"uShading", "uSilhouettes", "uLight"}, shaded);
    // Eq. 3 (point samples) and the continuous silhouette test read the range of emphasis.
    need(p, {"uEmphasis"}, !preint || silhouettes);
    need(p, {"uSilhouetteThreshold"}, shaded && (!preint || silhouettes));
    need(p, {"uPreint", "uPreintN"}, preint);
    need(p, {"uRefine"}, silhouettes);
    need(p,
         {"uHasAo", "uAoPage", "uAo", "uAoBlockLo", "uAoPageDim", "uAoAtlasSize", "uAoVoxel",
          "uAoShift", "uAoStrength"},
         ao);
}

const Includable* findIncludable(std::string_view name) {
    for (const Includable& i : kIncludable)
        if (name == i.name) return &i;
    return nullptr;
}

void resolveInto(std::string& out, std::string_view source, std::string_view file,
                 std::vector<std::string>& stack, std::vector<std::string>* included) {
    int line = 0;
    for (std::size_t at = 0; at < source.size();) {
        const std::size_t end = std::min(source.find('\n', at), source.size());
        const std::string_view text = source.substr(at, end - at);
        at = end + 1;
        ++line;
        const std::size_t first = text.find_first_not_of(" \t");
        if (first == std::string_view::npos || text.compare(first, 8, "#include") != 0) {
            out.append(text).append("\n");
            continue;
        }
        const std::size_t open = text.find('"', first),
                          close = open == text.npos ? open : text.find('"', open + 1);
        const std::string where = std::string(file) + ":" + std::to_string(line) + ": ";
        if (close == text.npos)
            throw plume::Error(where + "#include wants a quoted name: " + std::string(text));
        const std::string name(text.substr(open + 1, close - open - 1));
        const Includable* inc = findIncludable(name);
        if (!inc)
            throw plume::Error(where + "#include \"" + name +
                               "\": no such file among the shaders' includes");
        if (std::find(stack.begin(), stack.end(), name) != stack.end())
            throw plume::Error(where + "#include \"" + name + "\" includes itself");
        if (included && std::find(included->begin(), included->end(), name) == included->end())
            included->push_back(name);
        const long number = 1 + (inc - kIncludable);
        out += "#line 1 " + std::to_string(number) + "\n";
        stack.push_back(name);
        resolveInto(out, *inc->text, name, stack, included);
        stack.pop_back();
        // Back to the including file's numbering (its source string: 0 for a stage's own text).
        const auto self = findIncludable(file);
        out += "#line " + std::to_string(line + 1) + " " +
               std::to_string(self ? 1 + (self - kIncludable) : 0) + "\n";
    }
}

}  // namespace

std::string resolveIncludes(std::string_view source, std::string_view file,
                            std::vector<std::string>* included) {
    if (source.find("#include") == std::string_view::npos) return std::string(source);
    std::string out;
    std::vector<std::string> stack{std::string(file)};
    resolveInto(out, source, file, stack, included);
    if (source.back() != '\n') out.pop_back();  // as it was: no newline after its last line
    return out;
}

std::vector<std::string> includableFiles() {
    std::vector<std::string> names;
    for (const Includable& i : kIncludable) names.push_back(i.name);
    return names;
}

unsigned volumeVariantKey(bool shaded, bool gradient, bool ao, bool preintegrated,
                          bool silhouettes) noexcept {
    return (shaded ? kShaded : 0u) | (shaded && gradient ? kGradient : 0u) | (ao ? kAo : 0u) |
           (preintegrated ? kPreint : 0u) |
           (shaded && preintegrated && silhouettes ? kSilhouettes : 0u);
}

std::vector<unsigned> volumeVariantKeys() {
    std::vector<unsigned> keys;
    for (unsigned k = 0; k < 32; ++k)
        if (volumeVariantKey(k & kShaded, k & kGradient, k & kAo, k & kPreint, k & kSilhouettes) ==
            k)
            keys.push_back(k);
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
    ProgramSource p{name, {}, {}, "fullscreen.vert", "volume.frag", {}, {}};
    p.vertex = resolveIncludes(fullscreenVert, p.vertexFile, &p.includes);
    p.fragment = resolveIncludes(source, p.fragmentFile, &p.includes);
    volumeUniforms(p, key);
    return p;
}

ProgramSource program(std::string_view name) {
    for (const Fixed& f : kFixed)
        if (name == f.name) {
            ProgramSource p{f.name, {}, {}, f.vertexFile, f.fragmentFile, {}, {}};
            p.vertex = resolveIncludes(*f.vertex, p.vertexFile, &p.includes);
            p.fragment = resolveIncludes(*f.fragment, p.fragmentFile, &p.includes);
            for (const char* u : f.uniforms) p.uniforms.push_back({u, false});
            return p;
        }
    throw plume::Error("no shader program named '" + std::string(name) + "'");
}

std::vector<ProgramSource> everyProgram() {
    std::vector<ProgramSource> all;
    for (const Fixed& f : kFixed) all.push_back(program(f.name));
    for (unsigned key : volumeVariantKeys()) all.push_back(volumeProgram(key));
    return all;
}

}  // namespace plume::render::shaders
