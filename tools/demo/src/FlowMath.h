// SPDX-License-Identifier: MIT
// Private helpers shared by the analytic flow demos (karman, jet): a counter-based random
// generator, ramps, a small 3-vector, RK4 and the frame clock.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "plume/Error.h"

namespace plume::demo::flow {

inline constexpr double kPi = 3.14159265358979323846;

/// splitmix64 finaliser: a bijective 64-bit mix, good enough to decorrelate counters.
constexpr std::uint64_t mix64(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

/// One random stream per (seed, particle): the value depends only on its inputs, so seeding
/// is the same whatever thread handles the particle, and std's distributions (whose output is
/// implementation-defined) are avoided.
class ParticleRng {
  public:
    ParticleRng(std::uint64_t seed, std::uint64_t index)
        : state_(mix64(mix64(seed) ^ (index * 0xd1b54a32d192ed03ULL))) {}

    /// Uniform in [0, 1) with 53 random bits.
    double uniform() {
        state_ += 0x9e3779b97f4a7c15ULL;
        return static_cast<double>(mix64(state_) >> 11) * 0x1.0p-53;
    }

  private:
    std::uint64_t state_;
};

/// 0 below 0, 1 above 1, C1 in between: the ramps that switch flow features on and off.
inline double smoothstep(double s) {
    s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
    return s * s * (3.0 - 2.0 * s);
}

struct Vec3 {
    double x = 0, y = 0, z = 0;

    Vec3& operator+=(const Vec3& o) {
        x += o.x;
        y += o.y;
        z += o.z;
        return *this;
    }
    friend Vec3 operator+(Vec3 a, const Vec3& b) { return a += b; }
    friend Vec3 operator-(const Vec3& a, const Vec3& b) {
        return {a.x - b.x, a.y - b.y, a.z - b.z};
    }
    friend Vec3 operator*(double s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
    friend double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
    friend Vec3 cross(const Vec3& a, const Vec3& b) {
        return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    }
};

/// One classical Runge-Kutta step of length dt; the velocity fields at the start, middle and
/// end of the step are passed separately because callers precompute them per instant.
template <class State, class Start, class Mid, class End>
State rk4Step(const State& x, double dt, const Start& atStart, const Mid& atMid, const End& atEnd) {
    const State k1 = atStart(x);
    const State k2 = atMid(x + (0.5 * dt) * k1);
    const State k3 = atMid(x + (0.5 * dt) * k2);
    const State k4 = atEnd(x + dt * k3);
    return x + (dt / 6.0) * (k1 + 2.0 * (k2 + k3) + k4);
}

/// Output frames: `steps` frames spanning a fixed physical duration, so more steps sample the
/// same motion more finely; each frame interval is split into equal substeps of at most
/// `maxDt`.
struct FrameClock {
    double frameDt = 0;
    std::size_t substeps = 1;
    double dt = 0;

    FrameClock(std::size_t steps, double duration, double maxDt) {
        if (steps < 2) return;
        frameDt = duration / static_cast<double>(steps - 1);
        substeps = static_cast<std::size_t>(std::ceil(frameDt / maxDt - 1e-9));
        dt = frameDt / static_cast<double>(substeps);
    }
};

/// The checks every analytic demo shares; `what` names the demo in the message.
inline void checkOptions(std::size_t particles, std::size_t steps, const std::string& what) {
    if (particles == 0) throw plume::Error("demo '" + what + "': particles must be positive");
    if (steps == 0) throw plume::Error("demo '" + what + "': steps must be positive");
}

}  // namespace plume::demo::flow
