// SPDX-License-Identifier: MIT
// Every GL program the renderer links (render/src/ShaderPrograms.h: the same list and the same
// variant preambles the renderers build from) validated and linked by glslangValidator as GLSL
// 4.50 core, so what a strict driver rejects fails here and not on the first GPU machine. Mesa's
// compiler accepts more than the language allows; glslang is the reference front end.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "ShaderPrograms.h"
#include "plume/Error.h"

namespace plume::render::shaders {
// Test names and failure lines show the program's name, not its bytes.
void PrintTo(const ProgramSource& p, std::ostream* os) {
    *os << p.name;
}
}  // namespace plume::render::shaders

namespace fs = std::filesystem;
using plume::render::shaders::ProgramSource;

namespace {

struct ToolRun {
    int status = -1;
    std::string output;
};

ToolRun run(const std::string& command) {
    ToolRun r;
    FILE* p = ::popen((command + " 2>&1").c_str(), "r");
    if (!p) return r;
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.output.append(buf, n);
    const int s = ::pclose(p);
    r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
    return r;
}

fs::path folder() {
    const fs::path dir = fs::path(PLUME_TEST_OUTPUT) / "shader-validation";
    fs::create_directories(dir);
    return dir;
}

void write(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

/// glslangValidator on the two stages, linked: exit status 0 and no warning, else the log.
ToolRun validate(const std::string& name, const std::string& vertex, const std::string& fragment) {
    const fs::path vs = folder() / (name + ".vert"), fs_ = folder() / (name + ".frag");
    write(vs, vertex);
    write(fs_, fragment);
    return run("'" + std::string(PLUME_GLSLANG_VALIDATOR) + "' -l '" + vs.string() + "' '" +
               fs_.string() + "'");
}

std::string slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

class ShaderProgram : public ::testing::TestWithParam<ProgramSource> {};

}  // namespace

TEST_P(ShaderProgram, ValidatesAsGlsl450Core) {
    ASSERT_NE(std::string(PLUME_GLSLANG_VALIDATOR), "")
        << "glslangValidator was not found at configure time (Debian: glslang-tools, which "
           "tools/setup.sh installs)";
    const ProgramSource& p = GetParam();
    ASSERT_EQ(p.vertex.rfind("#version 450 core\n", 0), 0u)
        << p.vertexFile << " must start with #version 450 core";
    ASSERT_EQ(p.fragment.rfind("#version 450 core\n", 0), 0u)
        << p.fragmentFile << " must start with #version 450 core";
    const ToolRun r = validate(p.name, p.vertex, p.fragment);
    EXPECT_EQ(r.status, 0) << p.name << " (" << p.vertexFile << " + " << p.fragmentFile
                           << ") rejected; sources as compiled in " << folder() << ":\n"
                           << r.output;
    EXPECT_EQ(r.output.find("WARNING"), std::string::npos) << p.name << ":\n" << r.output;
}

INSTANTIATE_TEST_SUITE_P(Renderer, ShaderProgram,
                         ::testing::ValuesIn(plume::render::shaders::everyProgram()),
                         [](const ::testing::TestParamInfo<ProgramSource>& i) {
                             return i.param.name;
                         });

TEST(ShaderPrograms, EveryFileInShadersIsInAProgram) {
    namespace s = plume::render::shaders;
    std::set<std::string> used;
    auto file = [](const std::string& name) {
        return s::resolveIncludes(slurp(fs::path(PLUME_SOURCE_DIR) / "shaders" / name), name);
    };
    for (const ProgramSource& p : s::everyProgram()) {
        used.insert(p.vertexFile);
        used.insert(p.fragmentFile);
        used.insert(p.includes.begin(), p.includes.end());
        // The embedded text is the file's, its includes resolved (a stale embed would validate
        // the wrong source).
        if (p.name.rfind("volume", 0) != 0) {
            EXPECT_EQ(p.fragment, file(p.fragmentFile)) << p.fragmentFile;
        }
        EXPECT_EQ(p.vertex, file(p.vertexFile)) << p.vertexFile;
    }
    for (const auto& e : fs::directory_iterator(fs::path(PLUME_SOURCE_DIR) / "shaders"))
        EXPECT_TRUE(used.count(e.path().filename().string()))
            << e.path()
            << " is in no program of render/src/ShaderPrograms.cpp, so nothing validates it";
}

TEST(ShaderPrograms, RaycasterVariantsAreEveryKeyTheRendererAsksFor) {
    namespace s = plume::render::shaders;
    const std::vector<unsigned> keys = s::volumeVariantKeys();
    // shaded x gradient (only when shaded) x AO x pre-integration x silhouettes (only when both)
    EXPECT_EQ(keys.size(), 16u);
    for (bool shaded : {false, true})
        for (bool gradient : {false, true})
            for (bool ao : {false, true})
                for (bool preint : {false, true})
                    for (bool sil : {false, true})
                        EXPECT_NE(std::find(keys.begin(), keys.end(),
                                            s::volumeVariantKey(shaded, gradient, ao, preint, sil)),
                                  keys.end());
    const std::string f = s::volumeProgram(s::volumeVariantKey(true, true, false)).fragment;
    EXPECT_NE(f.find("#version 450 core\n#define PLUME_SHADED 1\n#define PLUME_GRADIENT 1\n#define "
                     "PLUME_AO 0\n#define PLUME_PREINT 0\n#define PLUME_SILHOUETTES 0\n"),
              std::string::npos);
}

// The validator is strict where it matters: a compatibility-profile built-in is an error in a
// core shader, and a stage interface mismatch fails the link.
TEST(ShaderPrograms, ValidatorRejectsWhatCoreForbids) {
    ASSERT_NE(std::string(PLUME_GLSLANG_VALIDATOR), "") << "glslangValidator not found";
    const std::string vs =
        "#version 450 core\nout vec2 vUv;\nvoid main() { vUv = vec2(0); gl_Position = vec4(0); }\n";
    EXPECT_NE(
        validate(
            "bad_core", vs,
            "#version 450 core\nin vec2 vUv;\nvoid main() { gl_FragColor = vec4(vUv, 0, 1); }\n")
            .status,
        0);
    EXPECT_NE(
        validate(
            "bad_link", vs,
            "#version 450 core\nin vec3 vUv;\nout vec4 c;\nvoid main() { c = vec4(vUv, 1); }\n")
            .status,
        0);
    EXPECT_EQ(
        validate(
            "good", vs,
            "#version 450 core\nin vec2 vUv;\nout vec4 c;\nvoid main() { c = vec4(vUv, 0, 1); }\n")
            .status,
        0);
}

// The include step (ShaderPrograms.h resolveIncludes): the included text between #line
// directives that keep the including file's numbering; a name that is not among the shaders'
// includes is an error naming the file, the line and the name.
TEST(ShaderIncludes, ResolvesNamedFilesAndKeepsLineNumbers) {
    namespace s = plume::render::shaders;
    std::vector<std::string> included;
    const std::string out =
        s::resolveIncludes("#version 450 core\n  #include \"sprite_size.glsl\"\nvoid main() {}\n",
                           "t.vert", &included);
    EXPECT_EQ(included, std::vector<std::string>{"sprite_size.glsl"});
    EXPECT_EQ(out.rfind("#version 450 core\n#line 1 1\n", 0), 0u) << out;
    EXPECT_NE(out.find("float spriteSize(float R, float w, float d, float pixelScale)"),
              std::string::npos);
    const std::string tail = "\n#line 3 0\nvoid main() {}\n";
    EXPECT_EQ(out.compare(out.size() - tail.size(), tail.size(), tail), 0) << out;
    EXPECT_EQ(s::resolveIncludes("no includes", "x.frag"), "no includes");
    EXPECT_NE(
        std::find(s::includableFiles().begin(), s::includableFiles().end(), "sprite_size.glsl"),
        s::includableFiles().end());
}

TEST(ShaderIncludes, AnUnknownNameIsAnErrorNamingFileLineAndName) {
    namespace s = plume::render::shaders;
    try {
        s::resolveIncludes("#version 450 core\n\n#include \"sprite_sizes.glsl\"\n", "spheres.vert");
        FAIL() << "no error";
    } catch (const plume::Error& e) {
        EXPECT_NE(std::string(e.what()).find("spheres.vert:3: #include \"sprite_sizes.glsl\""),
                  std::string::npos)
            << e.what();
    }
    EXPECT_THROW(s::resolveIncludes("#include sprite_size.glsl\n", "a.frag"),
                 plume::Error);  // unquoted
}
