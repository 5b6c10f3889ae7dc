// SPDX-License-Identifier: MIT
// The GL helpers that fail loudly (render/src/Gl.h): a program's declared uniforms checked at
// link time (a misspelt name is an error naming the program and the uniform; a name the variant
// compiles out is not, when declared optional), every program and raycaster variant linked with
// its own declarations, render targets' completeness, and the bind scope's restore.
#include <gtest/gtest.h>

#include <string>

#include "Gl.h"
#include "RenderTestSupport.h"
#include "ShaderPrograms.h"
#include "plume/Error.h"
#include "plume/render/Headless.h"

using namespace plume::render;

namespace {

const bool kPinned = plume::test::pinLlvmpipe();

HeadlessRenderer& context() {
    static HeadlessRenderer r;  // the context alone
    r.makeCurrent();
    return r;
}

/// The message of the plume::Error that `f` throws ("" when it throws none).
template <class F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const plume::Error& e) {
        return e.what();
    }
    return "";
}

void rename(shaders::ProgramSource& p, const std::string& from, const std::string& to,
            bool optional = false) {
    for (shaders::Uniform& u : p.uniforms)
        if (u.name == from) u.name = to, u.optional = optional;
}

}  // namespace

TEST(GlProgram, AMisspeltDeclaredUniformIsAnErrorNamingProgramAndUniform) {
    context();
    shaders::ProgramSource p = shaders::program("arrow");
    rename(p, "uHalfWidth", "uHalfWdith");
    const std::string e = errorOf([&] { gl::Program prog(p); });
    EXPECT_NE(e.find("program arrow"), std::string::npos) << e;
    EXPECT_NE(e.find("uHalfWdith"), std::string::npos) << e;
    std::printf("the message: %s\n", e.c_str());
}

TEST(GlProgram, AUniformTheShaderUsesButNobodyDeclaresIsAnError) {
    context();
    shaders::ProgramSource p = shaders::program("compose");
    rename(p, "uEdgeColour", "uEdgeColor", true);  // the misspelling optional: the real one unset
    const std::string e = errorOf([&] { gl::Program prog(p); });
    EXPECT_NE(e.find("program compose"), std::string::npos) << e;
    EXPECT_NE(e.find("uses uniform uEdgeColour"), std::string::npos) << e;
}

TEST(GlProgram, OptionalUniformsMayBeMissingAndSettingUndeclaredOnesThrows) {
    context();
    shaders::ProgramSource p = shaders::program("arrow");
    p.uniforms.push_back({"uCompiledOut", true});
    const gl::Program prog(p);
    EXPECT_TRUE(prog.active("uHalfWidth"));
    EXPECT_FALSE(prog.active("uCompiledOut"));
    EXPECT_NO_THROW(prog.set("uCompiledOut", 1.0f));  // a no-op, as GL does for location -1
    EXPECT_NO_THROW(prog.set("uHalfWidth", 0.5f));
    const std::string e = errorOf([&] { prog.set("uHalfWdith", 0.5f); });
    EXPECT_NE(e.find("program arrow"), std::string::npos) << e;
    EXPECT_NE(e.find("uHalfWdith is set but not declared"), std::string::npos) << e;
    EXPECT_NO_THROW(gl::check("uniform sets"));
}

TEST(GlProgram, ADuplicateDeclarationIsAnError) {
    context();
    shaders::ProgramSource p = shaders::program("arrow");
    p.uniforms.push_back({"uEye", false});
    EXPECT_NE(errorOf([&] { gl::Program prog(p); }).find("uEye is declared twice"),
              std::string::npos);
}

// Every program the renderer links, each raycaster variant included, with its own declarations:
// a variant whose required uniform the compiler dropped, or an undeclared active one, fails here.
// And the declarations are tight on Mesa (the baselines' driver; the GL spec leaves it to the
// driver whether an unused uniform is active): what a variant marks optional is compiled out, so
// no required uniform hides behind `optional` (where a misspelling would go unnoticed).
TEST(GlProgram, EveryProgramLinksWithItsDeclaredUniformsAndOptionalMeansCompiledOut) {
    const bool mesa = context().device().find("Mesa") != std::string::npos;
    for (const shaders::ProgramSource& p : shaders::everyProgram()) {
        SCOPED_TRACE(p.name);
        std::string e = errorOf([&] {
            const gl::Program prog(p);
            for (const shaders::Uniform& u : p.uniforms) {
                if (!mesa && u.optional) continue;
                EXPECT_EQ(prog.active(u.name), !u.optional)
                    << u.name << (u.optional ? " is optional" : " is required");
            }
        });
        EXPECT_EQ(e, "");
    }
}

TEST(RenderTarget, IncompleteIsAnErrorNamingTheTargetAndTheStatus) {
    context();
    // A depth format is not colour-renderable: the framebuffer is incomplete.
    const std::string e = errorOf([] {
        gl::RenderTarget t("probe target", 16, 8, {{GL_COLOR_ATTACHMENT0, GL_DEPTH_COMPONENT32F}});
    });
    EXPECT_NE(e.find("probe target"), std::string::npos) << e;
    EXPECT_NE(e.find("GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT"), std::string::npos) << e;
    const std::string size = errorOf([] {
        gl::RenderTarget t("probe target", 0, 8, {{GL_COLOR_ATTACHMENT0, GL_RGBA8}});
    });
    EXPECT_NE(size.find("probe target (0x8) is out of range"), std::string::npos) << size;
    glGetError();  // what the failed attempt left
}

TEST(RenderTarget, CompleteTargetAndTheBindScopeRestores) {
    context();
    gl::RenderTarget a(
        "a", 32, 16,
        {{GL_COLOR_ATTACHMENT0, GL_RGBA8}, {GL_DEPTH_ATTACHMENT, GL_DEPTH_COMPONENT32F}});
    const gl::RenderTarget b("b", 8, 4,
                             {{GL_COLOR_ATTACHMENT0, GL_RGBA8}, {GL_COLOR_ATTACHMENT1, GL_R32F}});
    EXPECT_TRUE(a.matches(32, 16));
    EXPECT_FALSE(a.matches(32, 17));
    EXPECT_NE(a.texture(0), 0u);
    EXPECT_NE(a.texture(1), a.texture(0));
    auto binding = [] {
        GLint f = -1;
        glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &f);
        return f;
    };
    auto viewport = [] {
        GLint v[4] = {-1, -1, -1, -1};
        glGetIntegerv(GL_VIEWPORT, v);
        return std::array<GLint, 4>{v[0], v[1], v[2], v[3]};
    };
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glViewport(1, 2, 3, 4);
    {
        const gl::BindScope outer(a);
        EXPECT_EQ(binding(), GLint(a.framebuffer()));
        EXPECT_EQ(viewport(), (std::array<GLint, 4>{0, 0, 32, 16}));
        try {
            const gl::BindScope inner(b);
            EXPECT_EQ(binding(), GLint(b.framebuffer()));
            throw plume::Error("a pass failed");
        } catch (const plume::Error&) {
        }
        EXPECT_EQ(binding(), GLint(a.framebuffer()));  // restored on the way out of the throw
        EXPECT_EQ(viewport(), (std::array<GLint, 4>{0, 0, 32, 16}));
    }
    EXPECT_EQ(binding(), 0);
    EXPECT_EQ(viewport(), (std::array<GLint, 4>{1, 2, 3, 4}));
    EXPECT_NO_THROW(gl::check("bind scope"));
}
