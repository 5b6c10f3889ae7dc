// SPDX-License-Identifier: MIT
#include "RayBounds.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "plume/Error.h"

namespace plume::render {

namespace {

constexpr std::uint32_t kTransparent = 0x80000000u;
constexpr int kMaxSide = 1022;  // lattice points up to 1023 fit 10 bits
constexpr float kNoFace = 3e38f;

}  // namespace

std::vector<std::uint32_t> boundaryFaces(const std::vector<std::uint32_t>& page,
                                         const std::array<int, 3>& dim) {
    const std::size_t nx = std::size_t(std::max(dim[0], 0)), ny = std::size_t(std::max(dim[1], 0)),
                      nz = std::size_t(std::max(dim[2], 0));
    if (page.size() != nx * ny * nz)
        throw plume::Error("ray bounds: the page table has " + std::to_string(page.size()) +
                           " entries, not " + std::to_string(nx * ny * nz));
    if (dim[0] > kMaxSide || dim[1] > kMaxSide || dim[2] > kMaxSide)
        throw plume::Error("ray bounds: a page table side exceeds " + std::to_string(kMaxSide) +
                           " blocks");
    auto sampled = [&](long x, long y, long z) {
        if (x < 0 || y < 0 || z < 0 || x >= long(nx) || y >= long(ny) || z >= long(nz))
            return false;
        const std::uint32_t e = page[(std::size_t(z) * ny + std::size_t(y)) * nx + std::size_t(x)];
        return e != 0 && !(e & kTransparent);
    };
    std::vector<std::uint32_t> faces;
    for (long z = 0; z <= long(nz); ++z)
        for (long y = 0; y <= long(ny); ++y)
            for (long x = 0; x <= long(nx); ++x) {
                // The faces at lattice point (x, y, z): between this block and the one before it
                // along each axis.
                const bool here = sampled(x, y, z);
                const std::uint32_t point =
                    std::uint32_t(x) | std::uint32_t(y) << 10 | std::uint32_t(z) << 20;
                if (here != sampled(x - 1, y, z) && y < long(ny) && z < long(nz))
                    faces.push_back(point);
                if (here != sampled(x, y - 1, z) && x < long(nx) && z < long(nz))
                    faces.push_back(point | 1u << 30);
                if (here != sampled(x, y, z - 1) && x < long(nx) && y < long(ny))
                    faces.push_back(point | 2u << 30);
            }
    return faces;
}

RayBounds::RayBounds() {
    mProgram = gl::Program(shaders::program("ray_bounds"));
    GLuint vao = 0;
    glCreateVertexArrays(1, &vao);
    mVao = gl::VertexArray(vao);
    gl::check("ray bounds set-up");
}

void RayBounds::setFaces(const std::vector<std::uint32_t>& page, const std::array<int, 3>& dim,
                         const double latticeOrigin[3], double blockSize) {
    mFaces.reset();
    mFaceCount = 0;
    mUsable = dim[0] <= kMaxSide && dim[1] <= kMaxSide && dim[2] <= kMaxSide;
    if (!mUsable) return;
    const std::vector<std::uint32_t> faces = boundaryFaces(page, dim);
    mFaceCount = faces.size();
    for (int a = 0; a < 3; ++a) mOrigin[a] = float(latticeOrigin[a]);
    mBlockSize = float(blockSize);
    // The sampled blocks' box, for the near-plane test.
    int lo[3] = {dim[0], dim[1], dim[2]}, hi[3] = {0, 0, 0};
    for (int z = 0; z < dim[2]; ++z)
        for (int y = 0; y < dim[1]; ++y)
            for (int x = 0; x < dim[0]; ++x) {
                const std::uint32_t e =
                    page[(std::size_t(z) * std::size_t(dim[1]) + std::size_t(y)) *
                             std::size_t(dim[0]) +
                         std::size_t(x)];
                if (e == 0 || (e & kTransparent)) continue;
                const int c[3] = {x, y, z};
                for (int a = 0; a < 3; ++a)
                    lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a] + 1);
            }
    for (int a = 0; a < 3; ++a) {
        mSampledLo[a] = latticeOrigin[a] + lo[a] * blockSize;
        mSampledHi[a] = latticeOrigin[a] + hi[a] * blockSize;
    }
    if (faces.empty()) return;
    GLuint b = 0;
    glCreateBuffers(1, &b);
    mFaces = gl::Buffer(b);
    glNamedBufferStorage(b, GLsizeiptr(faces.size() * sizeof(std::uint32_t)), faces.data(), 0);
    gl::check("ray bounds upload");
}

bool RayBounds::draw(const ViewSetup& view, double fovDeg, int width, int height) {
    if (!mUsable) return false;
    // Every point the near plane can clip lies within its corner's distance of the eye.
    const double tanHalf = std::tan(0.5 * fovDeg * M_PI / 180.0),
                 aspect = double(width) / double(height);
    const double reach =
        view.nearPlane * std::sqrt(1.0 + tanHalf * tanHalf * (1.0 + aspect * aspect));
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
        const double e = view.eye[a];
        const double d = e < mSampledLo[a]   ? mSampledLo[a] - e
                         : e > mSampledHi[a] ? e - mSampledHi[a]
                                             : 0.0;
        d2 += d * d;
    }
    if (mFaceCount > 0 && std::sqrt(d2) <= reach * 1.01 + 1e-3 * mBlockSize) return false;
    resize(width, height);
    const gl::BindScope bound(mFbo.get(), width, height);
    const float none[4] = {kNoFace, kNoFace, 0, 0};
    glClearNamedFramebufferfv(mFbo.get(), GL_COLOR, 0, none);
    glClearNamedFramebufferfi(mFbo.get(), GL_DEPTH_STENCIL, 0, 1.0f, 0);
    if (mFaceCount > 0) {
        mProgram.setMatrix("uViewProj", view.viewProj);
        mProgram.set("uEye", float(view.eye[0]), float(view.eye[1]), float(view.eye[2]));
        mProgram.set("uLatticeOrigin", mOrigin[0], mOrigin[1], mOrigin[2]);
        mProgram.set("uBlockSize", mBlockSize);
        glDisable(GL_DEPTH_TEST);
        glDisable(GL_CULL_FACE);
        glEnable(GL_BLEND);
        glBlendEquation(GL_MIN);
        glEnable(GL_STENCIL_TEST);
        glStencilFunc(GL_ALWAYS, 1, 0xff);
        glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
        glStencilMask(0xff);
        glUseProgram(mProgram.get());
        glBindVertexArray(mVao.get());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, mFaces.get());
        glDrawArrays(GL_TRIANGLES, 0, GLsizei(6 * mFaceCount));
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, 0);
        glBindVertexArray(0);
        glUseProgram(0);
        glBlendEquation(GL_FUNC_ADD);
        glDisable(GL_BLEND);
        glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
        glDisable(GL_STENCIL_TEST);
    }
    gl::check("ray bounds draw");
    return true;
}

void RayBounds::resize(int width, int height) {
    if (mFbo && mWidth == width && mHeight == height) return;
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
        throw plume::Error("the ray bounds (" + std::to_string(width) + "x" +
                           std::to_string(height) + ") are out of range");
    mBounds = gl::createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(mBounds.get(), 1, GL_RG32F, width, height);
    mStencil = gl::createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(mStencil.get(), 1, GL_DEPTH24_STENCIL8, width, height);
    for (GLuint t : {mBounds.get(), mStencil.get()}) {
        glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    GLuint fbo = 0;
    glCreateFramebuffers(1, &fbo);
    mFbo = gl::Framebuffer(fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, mBounds.get(), 0);
    glNamedFramebufferTexture(fbo, GL_DEPTH_STENCIL_ATTACHMENT, mStencil.get(), 0);
    const GLenum status = glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
        throw plume::Error("the ray bounds framebuffer (" + std::to_string(width) + "x" +
                           std::to_string(height) +
                           ") is incomplete: " + gl::framebufferStatusName(status));
    gl::check("ray bounds target");
    mWidth = width, mHeight = height;
}

RayBoundsCoverage RayBounds::coverage() const {
    RayBoundsCoverage c;
    if (!mFbo) return c;
    const std::size_t n = std::size_t(mWidth) * std::size_t(mHeight);
    std::vector<float> rg(2 * n);
    glGetTextureImage(mBounds.get(), 0, GL_RG, GL_FLOAT, GLsizei(rg.size() * sizeof(float)),
                      rg.data());
    gl::check("ray bounds read-back");
    c.pixels = n;
    for (std::size_t i = 0; i < n; ++i) c.marched += rg[2 * i] <= -rg[2 * i + 1];
    return c;
}

}  // namespace plume::render
