// SPDX-License-Identifier: MIT
#include "Gl.h"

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

void deleteTexture(GLuint id) { glDeleteTextures(1, &id); }
void deleteBuffer(GLuint id) { glDeleteBuffers(1, &id); }
void deleteFramebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
void deleteVertexArray(GLuint id) { glDeleteVertexArrays(1, &id); }
void deleteProgram(GLuint id) { glDeleteProgram(id); }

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

Program link(std::initializer_list<GLuint> shaders, const char* name) {
    Program p(glCreateProgram());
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

Program linkProgram(const std::string& vertex, const std::string& fragment, const char* name) {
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

Program linkProgram(const shaders::ProgramSource& source) {
    return linkProgram(source.vertex, source.fragment, source.name.c_str());
}

Program linkCompute(const std::string& source, const char* name) {
    return link({compile(GL_COMPUTE_SHADER, source, name)}, name);
}

}  // namespace plume::render::gl
