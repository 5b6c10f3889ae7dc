// SPDX-License-Identifier: MIT
// Private to the dam-break demo: its SPH model (parameters, kernel, the mirror images of the
// tank walls), the run (SphSolver.cpp) and its cache on disk (SphCache.cpp). The tracer field
// (SphField) is built on these.
#pragma once
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <optional>
#include <vector>

namespace plume::demo {

/// A weakly compressible SPH dam break in SI units. The tank is [0,tankX]x[0,tankY]x[0,tankZ]
/// with z up and closed on all six sides; the water column fills [0,columnX]x[0,tankY]x
/// [0,columnZ]. Every field takes part in the cache key, so changing one recomputes the run.
struct SphParams {
    double tankX = 1.6;
    double tankY = 0.2;
    double tankZ = 1.2;
    double columnX = 0.3;
    double columnZ = 0.6;
    double spacing = 0.025;    ///< initial lattice spacing dx
    double smoothing = 1.3;    ///< h / dx
    double soundSpeed = 25.0;  ///< c0 of the Tait equation, ~10 sqrt(g columnZ)
    double viscosity = 0.1;    ///< Monaghan alpha; at 0.05 a few sheet particles hit 13 m/s
    double diffusion = 0.1;    ///< delta-SPH density diffusion coefficient
    double gravity = 9.81;
    double restDensity = 1000.0;
    double courant = 0.4;
    double duration = 2.0;       ///< seconds of physical time covered by the frames
    std::uint32_t frames = 201;  ///< stored frames, evenly spaced over [0, duration]

    double h() const { return smoothing * spacing; }
    double support() const { return 2.0 * h(); }
    std::array<double, 3> tank() const { return {tankX, tankY, tankZ}; }
    std::array<std::size_t, 3> lattice() const {
        return {latticeCount(columnX), latticeCount(tankY), latticeCount(columnZ)};
    }
    std::size_t particleCount() const {
        const auto n = lattice();
        return n[0] * n[1] * n[2];
    }
    double frameTime(std::size_t frame) const {
        return duration * static_cast<double>(frame) / static_cast<double>(frames - 1);
    }
    /// The values the cache key is made of, in a fixed order.
    std::vector<double> key() const {
        return {tankX,   tankY,       tankZ,      columnX,   columnZ,
                spacing, smoothing,   soundSpeed, viscosity, diffusion,
                gravity, restDensity, courant,    duration,  static_cast<double>(frames)};
    }

  private:
    std::size_t latticeCount(double length) const {
        return static_cast<std::size_t>(std::lround(length / spacing));
    }
};

/// The Wendland C2 kernel in 3D with support 2h: W(r) and W'(r)/r. Unlike the cubic spline
/// its gradient does not flatten near r = 0, so compressed particles do not pair up.
class WendlandKernel {
  public:
    explicit WendlandKernel(double h)
        : mInvH(1.0 / h), mSigma(21.0 / (16.0 * std::numbers::pi * h * h * h)) {}

    double value(double r) const {
        const double q = r * mInvH;
        if (q >= 2.0) return 0.0;
        const double s = 1.0 - 0.5 * q;
        return mSigma * s * s * s * s * (2.0 * q + 1.0);
    }
    /// W'(r)/r, so that grad_i W(x_i - x_j) = (x_i - x_j) * gradientOverR(r); never positive.
    double gradientOverR(double r) const {
        const double q = r * mInvH;
        if (q >= 2.0) return 0.0;
        const double s = 1.0 - 0.5 * q;
        return -5.0 * mSigma * mInvH * mInvH * s * s * s;
    }

  private:
    double mInvH, mSigma;
};

/// Calls emit(position, velocity) for each mirror image, across the tank walls, of a point
/// closer than `reach` to them: one per near wall, plus the edge and corner images needed to
/// fill a kernel support that overlaps two or three walls. The normal velocity is reversed
/// (a free-slip wall), so the images both fill the missing kernel support and repel.
template <class Emit>
void forEachMirror(const std::array<double, 3>& tank, double reach, const double* p,
                   const double* v, Emit&& emit) {
    // side[a]: 0 no image, -1 image across the wall at 0, +1 across the wall at tank[a].
    int side[3];
    for (int a = 0; a < 3; ++a) side[a] = p[a] < reach ? -1 : (p[a] > tank[a] - reach ? 1 : 0);
    for (int mask = 1; mask < 8; ++mask) {
        bool usable = true;
        double q[3], u[3];
        for (int a = 0; a < 3; ++a) {
            q[a] = p[a];
            u[a] = v[a];
            if (!(mask & (1 << a))) continue;
            if (side[a] == 0) {
                usable = false;
                break;
            }
            q[a] = side[a] < 0 ? -p[a] : 2.0 * tank[a] - p[a];
            u[a] = -v[a];
        }
        if (usable) emit(q, u);
    }
}

/// Positions and velocities of every SPH particle at params.frames evenly spaced times.
/// Frame f, particle i is at index 3 * (f * particles + i) of xyz and velocity.
struct SphFrames {
    std::size_t particles = 0;
    std::vector<double> times;
    std::vector<float> xyz;
    std::vector<float> velocity;

    std::size_t frameCount() const { return times.size(); }
    const float* positionsAt(std::size_t frame) const { return xyz.data() + 3 * frame * particles; }
    const float* velocitiesAt(std::size_t frame) const {
        return velocity.data() + 3 * frame * particles;
    }
};

/// Runs the column collapse from rest. Deterministic: every particle sums its neighbours in a
/// fixed order, whatever the thread scheduling.
SphFrames runSph(const SphParams& params);

/// Bump on any change to the solver or the cache layout: old files then fall out of use.
inline constexpr std::uint32_t kSphCacheVersion = 1;

/// The cache file for `params` in `dir`; its name carries the version and every parameter.
std::filesystem::path sphCachePath(const SphParams& params, const std::filesystem::path& dir);

/// The frames stored at `path` if the file is complete, intact and made for `params`.
std::optional<SphFrames> readSphCache(const SphParams& params, const std::filesystem::path& path);

/// The SPH run for `params`: read from `dir`, or computed and then stored there under a
/// temporary name and renamed, so no reader ever sees half a file. A corrupt or truncated
/// file is recomputed. Throws plume::Error when `dir` cannot be created or written.
SphFrames loadOrRunSph(const SphParams& params, const std::filesystem::path& dir);

}  // namespace plume::demo
