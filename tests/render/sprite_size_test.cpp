// SPDX-License-Identifier: MIT
// The sprite-size rule exists once in GLSL (shaders/sprite_size.glsl, which sprites.vert and
// spheres.vert include) and once in C++ (render/src/SpriteSize.h, ParticleRenderer's choice of
// sprites or quads). Here the GLSL text, through the same include step, runs in a compute shader
// on inputs across every branch (on and off the view axis, both clamps of cos, a sphere reaching
// the eye's depth plane) and must give the C++ function's sizes to float rounding.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "Gl.h"
#include "RenderTestSupport.h"
#include "ShaderPrograms.h"
#include "SpriteSize.h"
#include "plume/render/Headless.h"

using namespace plume::render;

namespace {

const bool kPinned = plume::test::pinLlvmpipe();

struct Case {
    float R, w, d, pixelScale;
};

std::vector<Case> cases() {
    std::vector<Case> all;
    for (float R : {1e-4f, 0.01f, 0.3f, 2.0f, 40.0f})
        for (float w : {0.05f, 1.0f, 7.5f, 300.0f})
            for (float cosine : {1.2f, 1.0f, 0.93f, 0.5f, 0.06f, 0.01f})  // > 1: d < w (clamped)
                for (float pixelScale : {64.0f, 1448.2f})
                    all.push_back({R, w, w / cosine, pixelScale});
    all.push_back({1.0f, 1.0f, 1.0f, 500.0f});  // the front at the eye's depth: the 1e-6 floor
    all.push_back({2.0f, 1.0f, 3.0f, 500.0f});  // the front behind the eye: the floor again
    all.push_back({0.0f, 5.0f, 5.0f, 500.0f});  // no radius: 1 pixel
    all.push_back({0.5f, 4.0f, 0.0f, 500.0f});  // d = 0: the 1e-30 guard, cos clamped to 1
    return all;
}

std::vector<float> onGpu(const std::vector<Case>& in) {
    std::vector<std::string> included;
    const std::string source = shaders::resolveIncludes(
        "#version 450 core\n"
        "layout(local_size_x = 1) in;\n"
        "layout(std430, binding = 0) readonly buffer Cases { vec4 c[]; };\n"
        "layout(std430, binding = 1) writeonly buffer Sizes { float s[]; };\n"
        "#include \"sprite_size.glsl\"\n"
        "void main() {\n"
        "    uint i = gl_GlobalInvocationID.x;\n"
        "    s[i] = spriteSize(c[i].x, c[i].y, c[i].z, c[i].w);\n"
        "}\n",
        "sprite_size_test.comp", &included);
    EXPECT_EQ(included, std::vector<std::string>{"sprite_size.glsl"});
    const gl::ProgramHandle program = gl::linkCompute(source, "sprite size test");
    GLuint buffers[2];
    glCreateBuffers(2, buffers);
    glNamedBufferStorage(buffers[0], GLsizeiptr(in.size() * sizeof(Case)), in.data(), 0);
    glNamedBufferStorage(buffers[1], GLsizeiptr(in.size() * sizeof(float)), nullptr,
                         GL_MAP_READ_BIT);
    glUseProgram(program.get());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, buffers[0]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, buffers[1]);
    glDispatchCompute(GLuint(in.size()), 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::vector<float> out(in.size());
    glGetNamedBufferSubData(buffers[1], 0, GLsizeiptr(out.size() * sizeof(float)), out.data());
    glUseProgram(0);
    glDeleteBuffers(2, buffers);
    gl::check("sprite size compute");
    return out;
}

}  // namespace

TEST(SpriteSize, TheCppRuleGivesTheShadersSizes) {
    static_assert(sizeof(Case) == 16, "one vec4 per case");
    static HeadlessRenderer context;  // the context alone
    context.makeCurrent();
    const std::vector<Case> in = cases();
    const std::vector<float> gpu = onGpu(in);
    ASSERT_EQ(gpu.size(), in.size());
    for (std::size_t i = 0; i < in.size(); ++i) {
        const Case& c = in[i];
        const float cpu = spriteSize(c.R, c.w, c.d, c.pixelScale);
        // A few float operations, each within GLSL's precision (division 2.5 ulp): 1e-5 relative.
        EXPECT_NEAR(gpu[i], cpu, 1e-5 * std::abs(cpu))
            << "R " << c.R << " w " << c.w << " d " << c.d << " pixelScale " << c.pixelScale;
    }
}

TEST(SpriteSize, BothGlyphShadersIncludeTheRule) {
    for (const char* name : {"sprites", "spheres"}) {
        const shaders::ProgramSource p = shaders::program(name);
        EXPECT_EQ(p.includes, std::vector<std::string>{"sprite_size.glsl"}) << name;
        EXPECT_EQ(p.vertex.find("\n#include"), std::string::npos) << name;
        const std::size_t at = p.vertex.find("float spriteSize(");
        EXPECT_NE(at, std::string::npos) << name;
        EXPECT_EQ(p.vertex.find("float spriteSize(", at + 1), std::string::npos)
            << name << ": defined twice";
    }
}
