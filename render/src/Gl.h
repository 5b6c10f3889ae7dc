// SPDX-License-Identifier: MIT
// Move-only owners of GL objects (created and destroyed on the thread whose context is current),
// the checks the renderer runs after each GL call group, and the helpers that fail loudly where
// GL is silent: Program (declared uniforms), RenderTarget (completeness), BindScope (restore).
#pragma once
#include <epoxy/gl.h>

#include <array>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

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
using ProgramHandle = Handle<deleteProgram>;

Texture createTexture(GLenum target);
/// Compiles and links a vertex + fragment program; throws plume::Error with the info log.
/// (The renderers' programs are gl::Program, below; this is for benchmarks and tests.)
ProgramHandle linkProgram(const std::string& vertex, const std::string& fragment, const char* name);
/// Compiles and links a compute program; throws plume::Error with the info log.
ProgramHandle linkCompute(const std::string& source, const char* name);

/// One of the renderer's programs (ShaderPrograms.h) with its declared uniforms, looked up once
/// at link time. Fails loudly where GL is silent: a declared uniform that the linked program
/// lacks (location -1: misspelt, or gone from the shader) and is not optional, a uniform the
/// program uses that is not declared (nothing would set it), and setting an undeclared name are
/// plume::Errors naming the program and the uniform. Setting an optional uniform that the variant
/// compiled out does nothing.
class Program {
  public:
    Program() = default;
    /// Compiles, links and checks the uniforms; throws plume::Error as above or with the info log.
    explicit Program(const shaders::ProgramSource& source);

    GLuint get() const noexcept { return mHandle.get(); }
    explicit operator bool() const noexcept { return bool(mHandle); }
    const std::string& name() const noexcept { return mName; }
    /// Whether the linked program uses the declared uniform `name` (false: compiled out).
    bool active(std::string_view name) const { return location(name) >= 0; }

    void set(std::string_view name, int v) const;
    void set(std::string_view name, float v) const;
    void set(std::string_view name, float x, float y) const;
    void set(std::string_view name, float x, float y, float z) const;
    void set(std::string_view name, float x, float y, float z, float w) const;
    void set(std::string_view name, const std::array<int, 3>& v) const;
    void set(std::string_view name, const std::array<double, 3>& v) const;  ///< as floats
    void setMatrix(std::string_view name, const float* columnMajor4x4) const;

  private:
    /// The declared uniform's location (-1: optional and compiled out); throws when undeclared.
    GLint location(std::string_view name) const;

    ProgramHandle mHandle;
    std::string mName;
    std::vector<std::pair<std::string, GLint>> mUniforms;
};

/// The status glCheckNamedFramebufferStatus returned, by name ("GL_FRAMEBUFFER_INCOMPLETE_...").
std::string framebufferStatusName(GLenum status);

/// One texture of a RenderTarget.
struct Attachment {
    GLenum attachment;      ///< GL_COLOR_ATTACHMENTi or GL_DEPTH_ATTACHMENT
    GLenum internalFormat;  ///< GL_RGBA8, GL_R32F, GL_DEPTH_COMPONENT32F, ...
};

/// A framebuffer with a texture per attachment, all width x height, one level, nearest filtering
/// and clamped to the edge (render targets are read with texelFetch, blitted or read back). The
/// colour attachments are its draw buffers in the order given, the first its read buffer.
class RenderTarget {
  public:
    RenderTarget() = default;
    /// Creates the textures and the framebuffer; throws plume::Error naming `name` and the
    /// status when the framebuffer is incomplete.
    RenderTarget(std::string name, int width, int height,
                 std::initializer_list<Attachment> attachments);

    /// Whether it exists at this size (else the caller makes a new one).
    bool matches(int width, int height) const noexcept {
        return mFbo && mWidth == width && mHeight == height;
    }
    GLuint framebuffer() const noexcept { return mFbo.get(); }
    /// The texture of the i-th attachment given.
    GLuint texture(std::size_t i) const { return mTextures.at(i).get(); }
    int width() const noexcept { return mWidth; }
    int height() const noexcept { return mHeight; }

  private:
    Framebuffer mFbo;
    std::vector<Texture> mTextures;
    int mWidth = 0, mHeight = 0;
};

/// Binds `framebuffer` for drawing with the viewport (0, 0, width, height) and, when it goes out
/// of scope (an exception included), binds the framebuffer that was bound before and restores
/// the viewport.
class BindScope {
  public:
    BindScope(GLuint framebuffer, int width, int height);
    explicit BindScope(const RenderTarget& target)
        : BindScope(target.framebuffer(), target.width(), target.height()) {}
    ~BindScope();
    BindScope(const BindScope&) = delete;
    BindScope& operator=(const BindScope&) = delete;

  private:
    GLint mPrevious = 0;
    GLint mViewport[4] = {0, 0, 0, 0};
};

}  // namespace plume::render::gl
