// SPDX-License-Identifier: MIT
// Move-only owners of GL objects (created and destroyed on the thread whose context is current)
// and the checks the renderer runs after each GL call group.
#pragma once
#include <epoxy/gl.h>

#include <string>
#include <utility>

#include "ShaderPrograms.h"

namespace plume::render::gl {

/// Throws plume::Error naming `what` when glGetError reports something.
void check(const char* what);

template <void (*Delete)(GLuint)>
class Handle {
public:
    Handle() = default;
    explicit Handle(GLuint id) : mId(id) {}
    ~Handle() { reset(); }
    Handle(Handle&& o) noexcept : mId(std::exchange(o.mId, 0)) {}
    Handle& operator=(Handle&& o) noexcept {
        if (this != &o) reset(), mId = std::exchange(o.mId, 0);
        return *this;
    }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    GLuint get() const noexcept { return mId; }
    explicit operator bool() const noexcept { return mId != 0; }
    void reset() {
        if (mId) Delete(mId), mId = 0;
    }

private:
    GLuint mId = 0;
};

void deleteTexture(GLuint id);
void deleteBuffer(GLuint id);
void deleteFramebuffer(GLuint id);
void deleteVertexArray(GLuint id);
void deleteProgram(GLuint id);

using Texture = Handle<deleteTexture>;
using Buffer = Handle<deleteBuffer>;
using Framebuffer = Handle<deleteFramebuffer>;
using VertexArray = Handle<deleteVertexArray>;
using Program = Handle<deleteProgram>;

Texture createTexture(GLenum target);
/// Compiles and links a vertex + fragment program; throws plume::Error with the info log.
Program linkProgram(const std::string& vertex, const std::string& fragment, const char* name);
/// Compiles and links one of the renderer's programs (ShaderPrograms.h); throws as above.
Program linkProgram(const shaders::ProgramSource& source);
/// Compiles and links a compute program; throws plume::Error with the info log.
Program linkCompute(const std::string& source, const char* name);

}  // namespace plume::render::gl
