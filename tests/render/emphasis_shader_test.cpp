// SPDX-License-Identifier: MIT
// Eq. 3 as the GPU evaluates it: the raycaster's own emphasisAlpha(), cut out of the embedded
// shaders/volume.frag and run in a compute shader on every golden case of
// tests/data/golden/kde_eq1_eq2_eq3.json (float64 values computed independently), so a
// change to the shader's copy of eq. 3 that the C++ reference does not share fails here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "Gl.h"
#include "RenderTestSupport.h"
#include "Shaders.h"
#include "plume/render/Headless.h"

using namespace plume::render;

namespace {

/// The text of `float emphasisAlpha(float rho) { ... }` in the raycaster's fragment shader.
std::string shaderEmphasisFunction() {
    const std::string src = shaders::volumeFrag;
    const std::size_t begin = src.find("float emphasisAlpha(float rho)");
    if (begin == std::string::npos) return {};
    std::size_t i = src.find('{', begin);
    int depth = 0;
    for (; i < src.size(); ++i) {
        if (src[i] == '{') ++depth;
        if (src[i] == '}' && --depth == 0) break;
    }
    return src.substr(begin, i + 1 - begin);
}

}  // namespace

TEST(EmphasisShader, MatchesTheGoldenValues) {
    setenv("GALLIUM_DRIVER", "llvmpipe", 1);  // as the other render tests: one device for all
    std::ifstream in(plume::test::testData() / "golden/kde_eq1_eq2_eq3.json");
    ASSERT_TRUE(in) << "golden file missing";
    const nlohmann::json cases = nlohmann::json::parse(in).at("emphasis").at("cases");
    ASSERT_GE(cases.size(), 10u);
    const std::string function = shaderEmphasisFunction();
    ASSERT_FALSE(function.empty()) << "emphasisAlpha() not found in shaders/volume.frag";

    HeadlessRenderer context;  // the context alone
    // uEmphasis is a uniform in the raycaster; here a global set per case before the call.
    const std::string source =
        "#version 450 core\nlayout(local_size_x = 1) in;\n"
        "layout(std430, binding = 0) readonly buffer Cases { float c[]; };\n"
        "layout(std430, binding = 1) writeonly buffer Alphas { float a[]; };\n"
        "vec4 uEmphasis;\n" +
        function +
        "\nvoid main() {\n"
        "    uint i = gl_GlobalInvocationID.x;\n"
        "    uEmphasis = vec4(c[5 * i + 1], c[5 * i + 2], c[5 * i + 3], c[5 * i + 4]);\n"
        "    a[i] = emphasisAlpha(c[5 * i]);\n"
        "}\n";
    const gl::ProgramHandle program = gl::linkCompute(source, "emphasis test");
    std::vector<float> input;
    for (const auto& c : cases)
        for (const char* key : {"rho", "rho_min", "rho_max", "alpha1", "alpha2"})
            input.push_back(c.at(key).get<float>());
    GLuint buffers[2];
    glCreateBuffers(2, buffers);
    glNamedBufferStorage(buffers[0], GLsizeiptr(input.size() * sizeof(float)), input.data(), 0);
    glNamedBufferStorage(buffers[1], GLsizeiptr(cases.size() * sizeof(float)), nullptr,
                         GL_MAP_READ_BIT);
    glUseProgram(program.get());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, buffers[0]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, buffers[1]);
    glDispatchCompute(GLuint(cases.size()), 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::vector<float> alpha(cases.size());
    glGetNamedBufferSubData(buffers[1], 0, GLsizeiptr(alpha.size() * sizeof(float)), alpha.data());
    ASSERT_NO_THROW(gl::check("emphasis compute"));
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const double want = cases[i].at("alpha").get<double>();
        // float32 arithmetic on float32-rounded inputs: a few ulps of the value, relative.
        EXPECT_TRUE(std::isfinite(alpha[i])) << cases[i].dump();
        EXPECT_NEAR(alpha[i], want, 2e-6 * std::max(want, 1e-6)) << cases[i].dump();
    }
    glDeleteBuffers(2, buffers);
}
