// SPDX-License-Identifier: MIT
// Which GPU form of a sparse baked step samples fastest on this machine's GL (issue 6): the same
// ray march (1-voxel step, page-table block skipping, front-to-back, early termination) over one
// demo step, with only the density lookup changed:
//   atlas-r32f   the renderer's brick atlas of 9^3 bricks with a page table (R32F)
//   atlas-r16    the same atlas in 16-bit UNORM (density / max)
//   dense-r32f   one dense 3D texture of the active blocks' bounding box (R32F)
//   dense-r16    the same in 16-bit UNORM
//   nanovdb      the NanoVDB grid in a shader storage buffer through PNanoVDB.h (GLSL), its read
//                accessor, trilinear by hand (8 lookups)
// Prints frame time (min of repeats), the texture or buffer bytes, and the PSNR of each picture
// against atlas-r32f (the forms hold the same values, so differences are storage precision).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "BenchCommon.h"
#include "BenchNanoVdb.h"
#include "BrickVolume.h"  // render/src: the renderer's own atlas builder
#include "ColourMapTexture.h"
#include "Gl.h"
#include "ShaderPrograms.h"
#include "Shaders.h"
#include "plume/Bytes.h"
#include "plume/Error.h"
#include "plume/render/ColourMap.h"
#include "plume/render/Headless.h"
#include "plume/render/Image.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;

namespace {

const char* const kSamplingFrag = R"GLSL(
in vec2 vNdc;
out vec4 fragColour;
uniform mat4 uInvViewProj;
uniform vec3 uEye;
uniform usampler3D uPage;
uniform ivec3 uBlockLo;
uniform ivec3 uPageDim;
uniform float uVoxel;
uniform vec3 uBoxLo, uBoxHi;
uniform float uScale;  // density = stored * uScale
uniform sampler2D uColourMap;
uniform sampler3D uGradient;
#if defined(ATLAS)
uniform sampler3D uAtlas;
uniform ivec3 uSlots;
uniform vec3 uAtlasSize;
vec3 atlasCoord(uint slot, vec3 local) {
    int s = int(slot) - 1;
    ivec3 b = ivec3(s % uSlots.x, (s / uSlots.x) % uSlots.y, s / (uSlots.x * uSlots.y));
    return (vec3(b * 9) + local + 0.5) / uAtlasSize;
}
float rhoAt(vec3 u, uint slot, vec3 corner) { return texture(uAtlas, atlasCoord(slot, u - corner)).r; }
#elif defined(DENSE)
uniform sampler3D uDense;
uniform vec3 uDenseLo;    // voxel index of texel 0
uniform vec3 uDenseSize;
float rhoAt(vec3 u, uint slot, vec3 corner) { return texture(uDense, (u - uDenseLo + 0.5) / uDenseSize).r; }
#else
layout(std430, binding = 0) readonly buffer NanoBuffer { uint pnanovdb_buf_data[]; };
#define PNANOVDB_GLSL
PNANOVDB_SOURCE
pnanovdb_readaccessor_t acc;
pnanovdb_buf_t buf;
float voxelAt(ivec3 ijk) {
    pnanovdb_address_t a = pnanovdb_readaccessor_get_value_address(PNANOVDB_GRID_TYPE_FLOAT, buf, acc, ijk);
    return pnanovdb_read_float(buf, a);
}
float rhoAt(vec3 u, uint slot, vec3 corner) {
    vec3 f = floor(u);
    vec3 w = u - f;
    ivec3 i = ivec3(f);
    float c000 = voxelAt(i), c100 = voxelAt(i + ivec3(1, 0, 0)), c010 = voxelAt(i + ivec3(0, 1, 0)),
          c110 = voxelAt(i + ivec3(1, 1, 0)), c001 = voxelAt(i + ivec3(0, 0, 1)), c101 = voxelAt(i + ivec3(1, 0, 1)),
          c011 = voxelAt(i + ivec3(0, 1, 1)), c111 = voxelAt(i + ivec3(1, 1, 1));
    return mix(mix(mix(c000, c100, w.x), mix(c010, c110, w.x), w.y), mix(mix(c001, c101, w.x), mix(c011, c111, w.x), w.y), w.z);
}
#endif
uint pageAt(vec3 u) {
    ivec3 c = ivec3(floor(u / 8.0)) - uBlockLo;
    if (any(lessThan(c, ivec3(0))) || any(greaterThanEqual(c, uPageDim))) return 0u;
    return texelFetch(uPage, c, 0).r;
}
vec2 box(vec3 o, vec3 d, vec3 lo, vec3 hi) {
    vec3 inv = 1.0 / d, t0 = (lo - o) * inv, t1 = (hi - o) * inv;
    vec3 a = min(t0, t1), b = max(t0, t1);
    return vec2(max(max(a.x, a.y), a.z), min(min(b.x, b.y), b.z));
}
void main() {
#if !defined(ATLAS) && !defined(DENSE)
    pnanovdb_grid_handle_t grid;
    grid.address.byte_offset = 0u;
    pnanovdb_readaccessor_init(acc, pnanovdb_tree_get_root(buf, pnanovdb_grid_get_tree(buf, grid)));
#endif
    vec4 nearP = uInvViewProj * vec4(vNdc, -1.0, 1.0), farP = uInvViewProj * vec4(vNdc, 1.0, 1.0);
    vec3 dir = normalize(farP.xyz / farP.w - nearP.xyz / nearP.w);
    vec2 span = box(uEye, dir, uBoxLo, uBoxHi);
    vec3 colour = vec3(0.0);
    float alpha = 0.0;
    if (span.y > max(span.x, 0.0)) {
        float t0 = max(span.x, 0.0), n = 0.0;
        for (int guard = 0; guard < 100000; ++guard) {
            float t = t0 + (n + 0.5) * uVoxel;
            if (t > span.y || alpha >= 0.96) break;
            vec3 u = (uEye + t * dir) / uVoxel;
            vec3 corner = floor(u / 8.0) * 8.0;
            uint slot = pageAt(u);
            if (slot == 0u) {  // the same block skipping for every form: only the lookup differs
                vec2 b = box(uEye + t * dir, dir, corner * uVoxel, (corner + 8.0) * uVoxel);
                n = max(n + 1.0, ceil((t + b.y - t0) / uVoxel - 0.5));
                continue;
            }
            n += 1.0;
            float rho = clamp(rhoAt(u, slot, corner) * uScale, 0.0, 1.0);
#if defined(EMPHASIS)  // the renderer's eq. 3 branches, with its range at the defaults
            float a = rho < 1.0 ? rho * 0.5 : rho * mix(0.5, 0.05, rho);
            if (a <= 0.0) continue;
#else
            float a = 0.3 * rho;
#endif
#if defined(COLOURMAP)
            vec3 c = texture(uColourMap, vec2(rho * (255.0 / 256.0) + 0.5 / 256.0, 0.5)).rgb;
#else
            vec3 c = vec3(rho, 0.5 * rho, 1.0 - rho);
#endif
#if defined(GRADIENT)  // Phong from the baked gradient: one more (RGBA16F) fetch per sample
            vec3 g = texture(uGradient, atlasCoord(slot, u - corner)).rgb;
            float gl = length(g);
            if (gl > 0.0) c *= 0.35 + 0.65 * abs(dot(-g / gl, normalize(vec3(-0.4, -0.3, 0.85))));
#endif
            colour += (1.0 - alpha) * a * c;
            alpha += (1.0 - alpha) * a;
        }
    }
    fragColour = vec4(colour + (1.0 - alpha) * vec3(1.0), 1.0);
}
)GLSL";

struct Form {
    std::string name;
    std::string defines;
    std::vector<render::gl::Texture> textures;  // bound at units 1.. in order
    render::gl::Buffer ssbo;
    std::size_t bytes = 0;
    float scale = 1;  // density per stored unit, before the normalisation
    std::array<float, 3> denseLo{0, 0, 0}, denseSize{1, 1, 1};
    bool extra = false;  // the atlas plus more per-sample work: timed, not compared
    int raycaster = -1;  // >= 0: the renderer's own shaders/volume.frag with this shading model
    std::vector<std::pair<std::string, std::string>>
        edits;  // text replaced in it (what costs what)
};

render::gl::Texture texture3d(GLenum internal, const std::array<int, 3>& size, GLenum format,
                              GLenum type, const void* data, GLint filter) {
    render::gl::Texture t = render::gl::createTexture(GL_TEXTURE_3D);
    glTextureStorage3D(t.get(), 1, internal, size[0], size[1], size[2]);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage3D(t.get(), 0, 0, 0, 0, size[0], size[1], size[2], format, type, data);
    glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, filter);
    glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, filter);
    for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(t.get(), w, GL_CLAMP_TO_EDGE);
    return t;
}

std::vector<std::uint16_t> toUnorm16(const std::vector<float>& v, float max) {
    std::vector<std::uint16_t> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
        out[i] = std::uint16_t(std::lround(std::clamp(v[i] / max, 0.0f, 1.0f) * 65535.0f));
    return out;
}

std::string pnanovdbSource() {
    std::ifstream in(PLUME_PNANOVDB_HEADER);
    if (!in) throw plume::Error(std::string("cannot read ") + PLUME_PNANOVDB_HEADER);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "Sampling forms of a sparse baked step on this GL: brick atlas, dense texture, NanoVDB"};
    std::vector<std::string> names{"karman", "jet"};
    int size = 512, repeats = 3;
    std::size_t steps = 20;
    app.add_option("--demos", names, "Demos (their last of --steps frames)");
    app.add_option("--size", size, "Square image size")->capture_default_str();
    app.add_option("--steps", steps, "Demo steps generated")->capture_default_str();
    app.add_option("--repeats", repeats, "Timed repetitions (min)")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    try {
        render::HeadlessRenderer context;  // the context alone
        std::printf("device: %s\nload average: %s\n", context.device().c_str(),
                    bench::loadAverage().c_str());
        const std::string nanoSource = pnanovdbSource();
        for (const std::string& name : names) {
            const cache::BakedStep step = bench::bakeDemoLastFrame(name, steps, 12.0, true);
            const render::BrickVolume v = render::buildBrickVolume(step);
            const float maxRho = float(step.blocks.maxDensity);
            std::printf("\n%s: %llu particles, %zu active blocks, page table %dx%dx%d\n",
                        name.c_str(), static_cast<unsigned long long>(step.meta.particles),
                        v.bricks, v.pageDim[0], v.pageDim[1], v.pageDim[2]);
            const render::gl::Texture page = texture3d(GL_R32UI, v.pageDim, GL_RED_INTEGER,
                                                       GL_UNSIGNED_INT, v.page.data(), GL_NEAREST);
            // For the +colour map and +gradient rows: viridis as the renderer uploads it (RGBA8)
            // and the baked gradient in the renderer's RGBA16F atlas.
            render::gl::Texture colourMap;
            std::string colourMapName;
            render::updateColourMapTexture(colourMap, colourMapName, "viridis");
            const render::gl::Texture gradient = texture3d(GL_RGBA16F, v.atlasSize(), GL_RGB,
                                                           GL_FLOAT, v.gradient.data(), GL_LINEAR);

            std::vector<Form> forms;
            {
                const float scale = 1.0f / maxRho;
                Form f{"atlas-r32f", "#define ATLAS\n"};
                f.textures.push_back(texture3d(GL_R32F, v.atlasSize(), GL_RED, GL_FLOAT,
                                               v.density.data(), GL_LINEAR));
                f.bytes = v.density.size() * 4;
                f.scale = scale;
                forms.push_back(std::move(f));
                // The renderer's per-sample work on top of the atlas lookup, added one piece at a
                // time (a different picture: no PSNR).
                std::string defines = "#define ATLAS\n";
                const std::pair<const char*, const char*> extras[] = {{"EMPHASIS", "atlas +eq. 3"},
                                                                      {"COLOURMAP", " +colour map"},
                                                                      {"GRADIENT", " +gradient"}};
                for (const auto& [define, label] : extras) {
                    defines += std::string("#define ") + define + "\n";
                    Form e{label, defines};
                    e.textures.push_back(texture3d(GL_R32F, v.atlasSize(), GL_RED, GL_FLOAT,
                                                   v.density.data(), GL_LINEAR));
                    e.bytes = v.density.size() * 4 +
                              (std::strcmp(define, "GRADIENT") == 0 ? v.gradient.size() * 2 : 0);
                    e.scale = scale;
                    e.extra = true;
                    forms.push_back(std::move(e));
                }
                // The renderer's own fragment shader on the same atlas and camera (unshaded,
                // Phong).
                for (int shading : {0, 1}) {
                    Form r{shading == 0 ? "raycaster" : " +Phong", ""};
                    r.textures.push_back(texture3d(GL_R32F, v.atlasSize(), GL_RED, GL_FLOAT,
                                                   v.density.data(), GL_LINEAR));
                    r.bytes = v.density.size() * 4 + (shading ? v.gradient.size() * 2 : 0);
                    r.scale = scale;
                    r.extra = true;
                    r.raycaster = shading;
                    forms.push_back(std::move(r));
                }
                // What in it costs: the same shader with one part taken out
                // (PLUME_BENCH_DISSECT=1).
                if (std::getenv("PLUME_BENCH_DISSECT")) {
                    const std::vector<
                        std::pair<const char*, std::vector<std::pair<std::string, std::string>>>>
                        cuts = {
                            {" -first hit",
                             {{"if (hitT < 0.0 && alpha >= uFirstHitAlpha)", "if (false)"}}},
                            {" as one shader",
                             {{"#if PLUME_SHADED", "#if 1"}, {"#if PLUME_AO", "#if 1"}}},
                            {" -AO", {{"if (uHasAo) c *=", "if (false) c *="}}},
                            {" -step corr.", {{"if (uStepVoxels != 1.0) a =", "if (false) a ="}}},
                            {" -page cache", {{"if (corner != lastCorner) {", "if (true) {"}}},
                            {" -layer", {{"if (uHasLayer) {", "if (false) {"}}},
                        };
                    for (const auto& [label, edits] : cuts) {
                        Form r{label, ""};
                        r.textures.push_back(texture3d(GL_R32F, v.atlasSize(), GL_RED, GL_FLOAT,
                                                       v.density.data(), GL_LINEAR));
                        r.bytes = v.density.size() * 4;
                        r.scale = scale;
                        r.extra = true;
                        r.raycaster = 0;
                        r.edits = edits;
                        forms.push_back(std::move(r));
                    }
                }
                Form g{"atlas-r16", "#define ATLAS\n"};
                const auto u16 = toUnorm16(v.density, maxRho);
                g.textures.push_back(texture3d(GL_R16, v.atlasSize(), GL_RED, GL_UNSIGNED_SHORT,
                                               u16.data(), GL_LINEAR));
                g.bytes = u16.size() * 2;
                forms.push_back(std::move(g));
            }
            {
                // The dense box of the active blocks, texel (0,0,0) at voxel blockLo * 8.
                const std::array<int, 3> ds{8 * v.pageDim[0], 8 * v.pageDim[1], 8 * v.pageDim[2]};
                const std::size_t texels =
                    std::size_t(ds[0]) * std::size_t(ds[1]) * std::size_t(ds[2]);
                if (texels > (std::size_t(1) << 30) || std::max({ds[0], ds[1], ds[2]}) > 2048) {
                    std::printf("dense: %dx%dx%d texels, too large for one texture here: skipped\n",
                                ds[0], ds[1], ds[2]);
                } else {
                    std::vector<float> dense(texels, 0.0f);
                    const kernels::KdeBlocks& b = step.blocks;
                    for (std::size_t i = 0; i < b.blockCount(); ++i) {
                        const int ox = b.origins[i][0] - 8 * v.blockLo[0],
                                  oy = b.origins[i][1] - 8 * v.blockLo[1],
                                  oz = b.origins[i][2] - 8 * v.blockLo[2];
                        for (int z = 0; z < 8; ++z)
                            for (int y = 0; y < 8; ++y)
                                for (int x = 0; x < 8; ++x)  // OpenVDB leaf order: x slowest
                                    dense[(std::size_t(oz + z) * std::size_t(ds[1]) +
                                           std::size_t(oy + y)) *
                                              std::size_t(ds[0]) +
                                          std::size_t(ox + x)] =
                                        b.density[i * 512 + std::size_t((x * 8 + y) * 8 + z)];
                    }
                    Form f{"dense-r32f", "#define DENSE\n"};
                    f.textures.push_back(
                        texture3d(GL_R32F, ds, GL_RED, GL_FLOAT, dense.data(), GL_LINEAR));
                    f.bytes = texels * 4;
                    f.scale = 1.0f / maxRho;
                    f.denseLo = {float(8 * v.blockLo[0]), float(8 * v.blockLo[1]),
                                 float(8 * v.blockLo[2])};
                    f.denseSize = {float(ds[0]), float(ds[1]), float(ds[2])};
                    Form g{"dense-r16", "#define DENSE\n"};
                    const auto u16 = toUnorm16(dense, maxRho);
                    g.textures.push_back(
                        texture3d(GL_R16, ds, GL_RED, GL_UNSIGNED_SHORT, u16.data(), GL_LINEAR));
                    g.bytes = texels * 2;
                    g.denseLo = f.denseLo, g.denseSize = f.denseSize;
                    forms.push_back(std::move(f));
                    forms.push_back(std::move(g));
                }
            }
            {
                const std::vector<std::uint32_t> nano = bench::nanoVdbWords(step);
                Form f{"nanovdb", ""};
                GLuint id = 0;
                glCreateBuffers(1, &id);
                f.ssbo = render::gl::Buffer(id);
                glNamedBufferStorage(id, GLsizeiptr(nano.size() * 4), nano.data(), 0);
                f.bytes = nano.size() * 4;
                f.scale = 1.0f / maxRho;
                forms.push_back(std::move(f));
            }
            render::gl::check("sampling upload");

            // One camera for all forms: the renderer's default view of the active box.
            double lo[3], hi[3], org[3] = {0, 0, 0};
            for (int a = 0; a < 3; ++a) {
                lo[a] = 8.0 * v.blockLo[std::size_t(a)] * v.voxelSize;
                hi[a] = 8.0 * (v.blockLo[std::size_t(a)] + v.pageDim[std::size_t(a)]) * v.voxelSize;
            }
            const render::ViewSetup view = render::viewFor(render::Scene{}, lo, hi, org, 1.0);
            render::gl::Texture target = render::gl::createTexture(GL_TEXTURE_2D);
            glTextureStorage2D(target.get(), 1, GL_RGBA8, size, size);
            GLuint fbo = 0;
            glCreateFramebuffers(1, &fbo);
            render::gl::Framebuffer framebuffer(fbo);
            glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, target.get(), 0);
            GLuint vaoId = 0;
            glCreateVertexArrays(1, &vaoId);
            render::gl::VertexArray vao(vaoId);

            std::printf("%-14s %10s %10s %10s %9s\n", "form", "MiB", "ms", "vs atlas", "PSNR dB");
            render::Image reference;
            double referenceMs = 0;
            for (Form& f : forms) {
                std::string frag = "#version 450 core\n" + f.defines + kSamplingFrag;
                if (f.name == "nanovdb") frag.replace(frag.find("PNANOVDB_SOURCE"), 15, nanoSource);
                if (f.raycaster >= 0) {
                    // The variant the renderer compiles for this shading (ShaderPrograms.h).
                    frag = render::shaders::volumeProgram(
                               render::shaders::volumeVariantKey(f.raycaster != 0, true, false))
                               .fragment;
                    for (const auto& [from, to] : f.edits) {
                        const std::size_t at = frag.find(from);
                        if (at == std::string::npos)
                            throw plume::Error("dissection: '" + from + "' not in volume.frag");
                        frag.replace(at, from.size(), to);
                    }
                }
                const render::gl::ProgramHandle program =
                    render::gl::linkProgram(render::shaders::fullscreenVert, frag, f.name.c_str());
                const GLuint p = program.get();
                auto loc = [&](const char* n) { return glGetUniformLocation(p, n); };
                glProgramUniformMatrix4fv(p, loc("uInvViewProj"), 1, GL_FALSE, view.invViewProj);
                glProgramUniform3f(p, loc("uEye"), float(view.eye[0]), float(view.eye[1]),
                                   float(view.eye[2]));
                glProgramUniform1i(p, loc("uPage"), 0);
                glProgramUniform3i(p, loc("uBlockLo"), v.blockLo[0], v.blockLo[1], v.blockLo[2]);
                glProgramUniform3i(p, loc("uPageDim"), v.pageDim[0], v.pageDim[1], v.pageDim[2]);
                glProgramUniform1f(p, loc("uVoxel"), float(v.voxelSize));
                glProgramUniform3f(p, loc("uBoxLo"), float(lo[0]), float(lo[1]), float(lo[2]));
                glProgramUniform3f(p, loc("uBoxHi"), float(hi[0]), float(hi[1]), float(hi[2]));
                glProgramUniform1f(p, loc("uScale"), f.scale);
                glProgramUniform1i(p, loc("uAtlas"), 1);
                glProgramUniform1i(p, loc("uDense"), 1);
                glProgramUniform1i(p, loc("uColourMap"), 2);
                glProgramUniform1i(p, loc("uGradient"), 3);
                glProgramUniform3i(p, loc("uSlots"), v.slots[0], v.slots[1], v.slots[2]);
                const auto as = v.atlasSize();
                glProgramUniform3f(p, loc("uAtlasSize"), float(as[0]), float(as[1]), float(as[2]));
                glProgramUniform3f(p, loc("uDenseLo"), f.denseLo[0], f.denseLo[1], f.denseLo[2]);
                glProgramUniform3f(p, loc("uDenseSize"), f.denseSize[0], f.denseSize[1],
                                   f.denseSize[2]);
                if (f.raycaster >= 0) {  // its own uniform names, at the renderer's defaults
                    glProgramUniform1i(p, loc("uDensity"), 1);
                    glProgramUniform1i(p, loc("uGradient"), 3);
                    glProgramUniform1f(p, loc("uInvReference"), f.scale);
                    glProgramUniform4f(p, loc("uEmphasis"), 0.0f, 1.0f, 0.5f, 0.05f);
                    glProgramUniform1i(p, loc("uShading"), f.raycaster);
                    glProgramUniform1f(p, loc("uStepVoxels"), 1.0f);
                    glProgramUniform1i(p, loc("uSkipEmpty"), 1);
                    glProgramUniform3f(p, loc("uBackground"), 1.0f, 1.0f, 1.0f);
                    glProgramUniform3f(p, loc("uLight"), -0.4f / 1.0488f, -0.3f / 1.0488f,
                                       0.85f / 1.0488f);
                    glProgramUniform1f(p, loc("uFirstHitAlpha"), 0.5f);
                    glProgramUniformMatrix4fv(p, loc("uViewProj"), 1, GL_FALSE, view.viewProj);
                    // Samplers it does not use here still need units of their own (types per unit).
                    glProgramUniform1i(p, loc("uLayerColour"), 4);
                    glProgramUniform1i(p, loc("uLayerDepth"), 5);
                    glProgramUniform1i(p, loc("uAoPage"), 6);
                    glProgramUniform1i(p, loc("uAo"), 7);
                }
                double best = 1e30;
                render::Image img{
                    size, size,
                    std::vector<std::uint8_t>(std::size_t(size) * std::size_t(size) * 4)};
                for (int rep = 0; rep < repeats + 1;
                     ++rep) {  // the first draw also compiles: not timed
                    const auto t0 = std::chrono::steady_clock::now();
                    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
                    glViewport(0, 0, size, size);
                    glUseProgram(p);
                    glBindTextureUnit(0, page.get());
                    for (std::size_t t = 0; t < f.textures.size(); ++t)
                        glBindTextureUnit(GLuint(1 + t), f.textures[t].get());
                    glBindTextureUnit(2, colourMap.get());
                    glBindTextureUnit(3, gradient.get());
                    if (f.ssbo) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, f.ssbo.get());
                    glBindVertexArray(vao.get());
                    glDrawArrays(GL_TRIANGLES, 0, 3);
                    glReadPixels(0, 0, size, size, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
                    const double ms =
                        1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
                                  .count();
                    if (rep > 0) best = std::min(best, ms);
                }
                render::gl::check(f.name.c_str());
                if (reference.rgba.empty()) reference = img, referenceMs = best;
                std::printf("%-14s %10.2f %10.1f %10.2f", f.name.c_str(),
                            plume::toMiB(double(f.bytes)), best, referenceMs / best);
                if (f.extra)
                    std::printf(" %9s\n", "-");
                else
                    std::printf(" %9.1f\n", render::compareImages(img, reference, 0).psnr);
                std::fflush(stdout);
            }
        }
        std::printf("\npeak RSS %.0f MiB\n", bench::peakRssMiB());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "plume_bench_sampling: %s\n", e.what());
        return 1;
    }
    return 0;
}
