// SPDX-License-Identifier: MIT
#include "Gl.h"

#include <algorithm>
#include <cstdio>
#include <initializer_list>
#include <vector>

#include "plume/Error.h"

namespace plume::render::gl {

void check(const char* what) {
    std::string errors;
    for (GLenum e = glGetError(); e != GL_NO_ERROR; e = glGetError()) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "0x%04x ", e);
        errors += buf;
    }
    if (!errors.empty()) throw plume::Error(std::string("OpenGL error in ") + what + ": " + errors);
}

void deleteTexture(GLuint id) {
    glDeleteTextures(1, &id);
}
void deleteBuffer(GLuint id) {
    glDeleteBuffers(1, &id);
}
void deleteFramebuffer(GLuint id) {
    glDeleteFramebuffers(1, &id);
}
void deleteVertexArray(GLuint id) {
    glDeleteVertexArrays(1, &id);
}
void deleteProgram(GLuint id) {
    glDeleteProgram(id);
}

Texture createTexture(GLenum target) {
    GLuint id = 0;
    glCreateTextures(target, 1, &id);
    return Texture(id);
}

namespace {

GLuint compile(GLenum type, const std::string& source, const char* name) {
    const GLuint s = glCreateShader(type);
    const char* text = source.c_str();
    glShaderSource(s, 1, &text, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
        std::vector<char> log(std::size_t(std::max(len, 1)));
        glGetShaderInfoLog(s, len, nullptr, log.data());
        glDeleteShader(s);
        throw plume::Error(std::string("shader ") + name + " does not compile: " + log.data());
    }
    return s;
}

}  // namespace

namespace {

ProgramHandle link(std::initializer_list<GLuint> shaders, const char* name) {
    ProgramHandle p(glCreateProgram());
    for (GLuint s : shaders) glAttachShader(p.get(), s);
    glLinkProgram(p.get());
    for (GLuint s : shaders) glDeleteShader(s);
    GLint ok = 0;
    glGetProgramiv(p.get(), GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetProgramiv(p.get(), GL_INFO_LOG_LENGTH, &len);
        std::vector<char> log(std::size_t(std::max(len, 1)));
        glGetProgramInfoLog(p.get(), len, nullptr, log.data());
        throw plume::Error(std::string("program ") + name + " does not link: " + log.data());
    }
    return p;
}

}  // namespace

ProgramHandle linkProgram(const std::string& vertex, const std::string& fragment,
                          const char* name) {
    const GLuint vs = compile(GL_VERTEX_SHADER, vertex, name);
    GLuint fs = 0;
    try {
        fs = compile(GL_FRAGMENT_SHADER, fragment, name);
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    return link({vs, fs}, name);
}

ProgramHandle linkCompute(const std::string& source, const char* name) {
    return link({compile(GL_COMPUTE_SHADER, source, name)}, name);
}

namespace {

/// The names of the program's active uniforms (arrays without "[0]"; built-ins left out).
std::vector<std::string> activeUniforms(GLuint program) {
    GLint count = 0, longest = 0;
    glGetProgramiv(program, GL_ACTIVE_UNIFORMS, &count);
    glGetProgramiv(program, GL_ACTIVE_UNIFORM_MAX_LENGTH, &longest);
    std::vector<std::string> names;
    std::vector<char> buf(std::size_t(std::max(longest, 1)) + 1);
    for (GLint i = 0; i < count; ++i) {
        GLsizei length = 0;
        glGetActiveUniformName(program, GLuint(i), GLsizei(buf.size()), &length, buf.data());
        std::string n(buf.data(), std::size_t(length));
        if (n.rfind("gl_", 0) == 0) continue;
        if (n.size() > 3 && n.compare(n.size() - 3, 3, "[0]") == 0) n.resize(n.size() - 3);
        names.push_back(std::move(n));
    }
    return names;
}

}  // namespace

Program::Program(const shaders::ProgramSource& source)
    : mHandle(linkProgram(source.vertex, source.fragment, source.name.c_str())),
      mName(source.name) {
    const std::string where =
        "program " + mName + " (" + source.vertexFile + " + " + source.fragmentFile + ")";
    for (const shaders::Uniform& u : source.uniforms) {
        for (const auto& [name, location] : mUniforms)
            if (name == u.name)
                throw plume::Error(where + ": uniform " + u.name + " is declared twice");
        const GLint l = glGetUniformLocation(mHandle.get(), u.name.c_str());
        if (l < 0 && !u.optional)
            throw plume::Error(
                where + ": the linked shader has no uniform " + u.name +
                " (misspelt, gone from the shader, or compiled out of this variant without being "
                "declared optional in render/src/ShaderPrograms.cpp)");
        mUniforms.emplace_back(u.name, l);
    }
    for (const std::string& used : activeUniforms(mHandle.get())) {
        bool declared = false;
        for (const auto& [name, location] : mUniforms) declared = declared || name == used;
        if (!declared)
            throw plume::Error(
                where + ": the shader uses uniform " + used +
                ", which is not declared in render/src/ShaderPrograms.cpp, so nothing sets it");
    }
}

GLint Program::location(std::string_view name) const {
    for (const auto& [n, l] : mUniforms)
        if (n == name) return l;
    throw plume::Error("program " + mName + ": uniform " + std::string(name) +
                       " is set but not declared (render/src/ShaderPrograms.cpp)");
}

void Program::set(std::string_view n, int v) const {
    glProgramUniform1i(get(), location(n), v);
}
void Program::set(std::string_view n, float v) const {
    glProgramUniform1f(get(), location(n), v);
}
void Program::set(std::string_view n, float x, float y) const {
    glProgramUniform2f(get(), location(n), x, y);
}
void Program::set(std::string_view n, float x, float y, float z) const {
    glProgramUniform3f(get(), location(n), x, y, z);
}
void Program::set(std::string_view n, float x, float y, float z, float w) const {
    glProgramUniform4f(get(), location(n), x, y, z, w);
}
void Program::set(std::string_view n, const std::array<int, 3>& v) const {
    glProgramUniform3i(get(), location(n), v[0], v[1], v[2]);
}
void Program::set(std::string_view n, const std::array<double, 3>& v) const {
    set(n, float(v[0]), float(v[1]), float(v[2]));
}
void Program::setMatrix(std::string_view n, const float* m) const {
    glProgramUniformMatrix4fv(get(), location(n), 1, GL_FALSE, m);
}

std::string framebufferStatusName(GLenum status) {
    switch (status) {
        case GL_FRAMEBUFFER_COMPLETE:
            return "GL_FRAMEBUFFER_COMPLETE";
        case GL_FRAMEBUFFER_UNDEFINED:
            return "GL_FRAMEBUFFER_UNDEFINED";
        case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT:
            return "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT";
        case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT:
            return "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT";
        case GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER:
            return "GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER";
        case GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER:
            return "GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER";
        case GL_FRAMEBUFFER_UNSUPPORTED:
            return "GL_FRAMEBUFFER_UNSUPPORTED";
        case GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE:
            return "GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE";
        case GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS:
            return "GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS";
        case 0:
            return "0 (the status query itself failed)";
        default: {
            char buf[32];
            std::snprintf(buf, sizeof buf, "0x%04x", status);
            return buf;
        }
    }
}

RenderTarget::RenderTarget(std::string name, int width, int height,
                           std::initializer_list<Attachment> attachments) {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
        throw plume::Error("the " + name + " (" + std::to_string(width) + "x" +
                           std::to_string(height) + ") is out of range");
    GLuint fbo = 0;
    glCreateFramebuffers(1, &fbo);
    mFbo = Framebuffer(fbo);
    std::vector<GLenum> drawBuffers;
    for (const Attachment& a : attachments) {
        Texture t = createTexture(GL_TEXTURE_2D);
        glTextureStorage2D(t.get(), 1, a.internalFormat, width, height);
        glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTextureParameteri(t.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTextureParameteri(t.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        glNamedFramebufferTexture(fbo, a.attachment, t.get(), 0);
        if (a.attachment >= GL_COLOR_ATTACHMENT0 && a.attachment <= GL_COLOR_ATTACHMENT15)
            drawBuffers.push_back(a.attachment);
        mTextures.push_back(std::move(t));
    }
    glNamedFramebufferDrawBuffers(fbo, GLsizei(drawBuffers.size()), drawBuffers.data());
    glNamedFramebufferReadBuffer(fbo, drawBuffers.empty() ? GL_NONE : drawBuffers[0]);
    const GLenum status = glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
        throw plume::Error("the " + name + " framebuffer (" + std::to_string(width) + "x" +
                           std::to_string(height) +
                           ") is incomplete: " + framebufferStatusName(status));
    check(("the " + name + " framebuffer").c_str());
    mWidth = width, mHeight = height;
}

BindScope::BindScope(GLuint framebuffer, int width, int height) {
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &mPrevious);
    glGetIntegerv(GL_VIEWPORT, mViewport);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
    glViewport(0, 0, width, height);
}

BindScope::~BindScope() {
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(mPrevious));
    glViewport(mViewport[0], mViewport[1], mViewport[2], mViewport[3]);
}

}  // namespace plume::render::gl
