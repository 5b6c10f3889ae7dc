// SPDX-License-Identifier: MIT
// Jet: four self-similar round jets (Landau-Squire, Schlichting's jet near its axis) issuing from
// the floor, tilted inward so they merge, plus a regularised vortex ring heading the plume. Every
// part derives from a Stokes stream function, so the field is exactly divergence-free.
// See docs/demos/jet.md.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "FlowMath.h"
#include "Generators.h"

namespace plume::demo {
namespace {

using flow::kPi;
using flow::Vec3;

// Units: lengths of the order of the nozzle spacing; jet speeds of a few units just above the
// nozzles.
constexpr double kNozzle = 1.3;        // nozzles at (+-a, 0, 0) and (0, +-a, 0) on z = 0
constexpr double kTiltDegrees = 10.0;  // inward, so the axes cross at z = a / tan(tilt)
constexpr double kNozzleRadius = 0.1;  // desingularises the point force
constexpr double kSpread = 8.0;        // gamma: half-width r_1/2 = 1.287 s / gamma
constexpr double kViscosity = 0.012;   // nu (eddy): centreline speed 2 nu gamma^2 / s
constexpr double kRampTime = 1.0;      // the jets reach full strength after this
constexpr double kDuration = 4.5;      // first to last frame, whatever the frame count
constexpr double kMaxDt = 0.1;         // substep bound, for the ramps and the moving ring
constexpr double kMaxStep = 0.04;      // ...and a particle moves at most this far in one
constexpr double kRingCirculation = 10.0;
constexpr double kRingOnset = 1.0;     // the head vortex forms once the streams have merged
constexpr double kRingFormTime = 1.5;  // ...growing to full circulation over this time
constexpr double kRingStartZ = 1.5;    // ring centre height at t = 0...
constexpr double kRingRate = 6.0;      // ...then z_c = sqrt(z0^2 + rate t), a starting jet's tip
constexpr double kRingRadius = 1.0;    // ring radius at z0...
constexpr double kRingGrowth = 0.15;   // ...growing by this per unit rise
constexpr double kRingCore = 0.25;     // Rosenhead-Moore core, as a fraction of the radius
constexpr double kSeedZ = 0.2;         // seed sphere: centre (0, 0, kSeedZ), around nozzles
constexpr double kSeedRadius = 1.5;

struct RoundJet {
    Vec3 origin;  // the point force, on the floor
    Vec3 axis;    // unit
};

std::array<RoundJet, 4> makeJets() {
    std::array<RoundJet, 4> jets;
    for (int k = 0; k < 4; ++k) {
        const double phi = 0.5 * kPi * k;
        const Vec3 out{std::cos(phi), std::sin(phi), 0.0};
        const double tilt = kTiltDegrees * kPi / 180.0;
        const Vec3 axis = std::cos(tilt) * Vec3{0, 0, 1} + (-std::sin(tilt)) * out;
        jets[k] = {kNozzle * out, axis};
    }
    return jets;
}

/// The round jet of a point force (Landau-Squire), psi = 2 nu r^2 / (A R - s) with R the
/// distance to the nozzle and A = 1 + 2/gamma^2, which near the axis is Schlichting's
/// psi = nu s xi^2 / (1 + xi^2/4), xi = gamma r / s. Unlike Schlichting's slender-jet form it
/// holds all round the nozzle: fluid is drawn in from behind and from the sides, so the
/// seeded fluid near the inflow feeds the streams. R^2 gets the nozzle radius squared added,
/// which keeps psi a stream function (so the field stays divergence-free) and bounds it.
Vec3 jetVelocity(const RoundJet& jet, const Vec3& p) {
    constexpr double kA = 1.0 + 2.0 / (kSpread * kSpread);
    const Vec3 d = p - jet.origin;
    const double s = dot(d, jet.axis);
    const Vec3 radial = d - s * jet.axis;
    const double r2 = dot(radial, radial);
    const double big = std::sqrt(s * s + r2 + kNozzleRadius * kNozzleRadius);
    const double e = kA * big - s;
    // u_s = (1/r) d(psi)/dr = 2 nu (2 e - A r^2 / R) / e^2 and u_r = -(1/r) d(psi)/ds =
    // 2 nu r (A s / R - 1) / e^2, the radial part written per unit r; one division serves both.
    const double c = 2.0 * kViscosity / (e * e * big);
    return (c * (2.0 * e * big - kA * r2)) * jet.axis + (c * (kA * s - big)) * radial;
}

/// The ring's Stokes stream function is Psi = rho^2 f with f = A_phi / rho; in units of the
/// ring radius, f = (Gamma/R) F(P, Z). F is tabulated as its excess over the far-field dipole
/// and interpolated bicubically (Catmull-Rom), and the velocity u_rho = -rho f_z,
/// u_z = 2 f + rho f_rho is taken from the interpolant's own derivatives, so it is exactly
/// divergence-free whatever the interpolation error.
class RingTable {
  public:
    RingTable() : values_((kCells + 3) * (kCells + 3)) {
        tbb::parallel_for(0, kCells + 3, [&](int j) {
            for (int i = 0; i < kCells + 3; ++i) values_[index(i, j)] = excess(i - 1, j - 1);
        });
    }

    struct Sample {
        double f, fp, fz;  // F and its partial derivatives
    };

    /// F at (P >= 0, Z).
    Sample operator()(double p, double z) const {
        const double q = p * p + z * z + 1.0 + kRingCore * kRingCore;
        const double inv = 1.0 / (q * q * std::sqrt(q));
        Sample out{0.25 * q * inv, -0.75 * p * inv, -0.75 * z * inv};
        const double az = std::abs(z);
        if (p >= kExtent || az >= kExtent) return out;
        const double gp = p / kStep, gz = az / kStep;
        const int i = static_cast<int>(gp), j = static_cast<int>(gz);
        double wp[4], dp[4], wz[4], dz[4];
        catmullRom(gp - i, wp, dp);
        catmullRom(gz - j, wz, dz);
        double v = 0, vp = 0, vz = 0;
        for (int b = 0; b < 4; ++b) {
            double row = 0, rowp = 0;
            for (int a = 0; a < 4; ++a) {
                const double x = values_[index(i + a, j + b)];
                row += wp[a] * x;
                rowp += dp[a] * x;
            }
            v += wz[b] * row;
            vp += wz[b] * rowp;
            vz += dz[b] * row;
        }
        out.f += v;
        out.fp += vp / kStep;
        out.fz += (z < 0 ? -vz : vz) / kStep;
        return out;
    }

  private:
    static constexpr int kCells = 128;
    static constexpr double kExtent = 4.0;  // past this the dipole term alone is used
    static constexpr double kStep = kExtent / kCells;

    /// F minus the dipole at node (i, j); F is even in P and in Z, which fills the ghost nodes.
    static double excess(int i, int j) {
        const double p = std::abs(i) * kStep, z = std::abs(j) * kStep;
        if (i == 0) return 0.0;           // F equals the dipole on the axis
        constexpr int kQuadrature = 512;  // trapezoid rule, exponentially accurate here
        const double a = p * p + 1.0 + z * z + kRingCore * kRingCore;
        double sum = 0;
        for (int k = 0; k < kQuadrature; ++k) {
            const double c = std::cos(2.0 * kPi * (k + 0.5) / kQuadrature);
            sum += c / std::sqrt(a - 2.0 * p * c);
        }
        const double f = sum * (2.0 * kPi / kQuadrature) / (4.0 * kPi * p);
        return f - 0.25 / (a * std::sqrt(a));
    }

    static void catmullRom(double t, double w[4], double d[4]) {
        const double t2 = t * t, t3 = t2 * t;
        w[0] = 0.5 * (-t3 + 2 * t2 - t);
        w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
        w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
        w[3] = 0.5 * (t3 - t2);
        d[0] = 0.5 * (-3 * t2 + 4 * t - 1);
        d[1] = 0.5 * (9 * t2 - 10 * t);
        d[2] = 0.5 * (-9 * t2 + 8 * t + 1);
        d[3] = 0.5 * (3 * t2 - 2 * t);
    }

    // Node (i, j) of the stencil starting one cell before cell (i, j).
    static std::size_t index(int i, int j) {
        return static_cast<std::size_t>(j) * (kCells + 3) + static_cast<std::size_t>(i);
    }

    std::vector<double> values_;
};

class JetField {
  public:
    Vec3 operator()(const Vec3& p, double t) const {
        Vec3 u{};
        for (const RoundJet& jet : jets_) u += jetVelocity(jet, p);
        u = flow::smoothstep(t / kRampTime) * u;
        const double form = flow::smoothstep((t - kRingOnset) / kRingFormTime);
        if (form == 0.0) return u;
        const double zc = std::sqrt(kRingStartZ * kRingStartZ + kRingRate * t);
        const double radius = kRingRadius + kRingGrowth * (zc - kRingStartZ);
        const double rho = std::sqrt(p.x * p.x + p.y * p.y);
        const RingTable::Sample f = ring_(rho / radius, (p.z - zc) / radius);
        // u_rho = -rho f_z and u_z = 2 f + rho f_rho, with f = (Gamma / R) F(rho/R, zeta/R).
        const double k = kRingCirculation * form / radius;
        return u + Vec3{-k * f.fz * p.x / radius, -k * f.fz * p.y / radius,
                        k * (2.0 * f.f + rho / radius * f.fp)};
    }

  private:
    std::array<RoundJet, 4> jets_ = makeJets();
    RingTable ring_;
};

}  // namespace

SeedRegion generateJet(const DemoOptions& options, const FrameSink& sink) {
    flow::checkOptions(options.particles, options.steps, "jet");
    const std::size_t n = options.particles;
    const flow::FrameClock clock(options.steps, kDuration, kMaxDt);
    const JetField field;

    std::vector<Vec3> pos(n), vel(n);
    std::vector<float> xyz(3 * n), velOut(3 * n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        flow::ParticleRng rng(options.seed, i);
        const double r = kSeedRadius * std::cbrt(rng.uniform());
        const double cosTheta = 2.0 * rng.uniform() - 1.0;
        const double phi = 2.0 * kPi * rng.uniform();
        const double sinTheta = std::sqrt(1.0 - cosTheta * cosTheta);
        pos[i] = {r * sinTheta * std::cos(phi), r * sinTheta * std::sin(phi),
                  kSeedZ + r * cosTheta};
    });

    // vel[i] is always the field at pos[i] at the current frame's time: it is output, and it
    // is the first RK4 stage of the next frame.
    auto store = [&](std::size_t i, const Vec3& u) {
        vel[i] = u;
        const Vec3& p = pos[i];
        xyz[3 * i] = static_cast<float>(p.x);
        xyz[3 * i + 1] = static_cast<float>(p.y);
        xyz[3 * i + 2] = static_cast<float>(p.z);
        velOut[3 * i] = static_cast<float>(u.x);
        velOut[3 * i + 1] = static_cast<float>(u.y);
        velOut[3 * i + 2] = static_cast<float>(u.z);
    };
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) { store(i, field(pos[i], 0.0)); });
    sink(Frame{0.0, xyz, velOut});
    if (options.progress) options.progress(1, options.steps);

    for (std::size_t frame = 1; frame < options.steps; ++frame) {
        const double t0 = clock.frameDt * static_cast<double>(frame - 1);
        tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
            // Each particle picks its own substep count from its speed, so the fast jet cores
            // are resolved without slowing the far field; the choice depends only on the
            // particle, not the thread. While the jets ramp up this underestimates, harmlessly:
            // the field is weak then.
            const double reach = clock.frameDt * std::sqrt(dot(vel[i], vel[i])) / kMaxStep;
            const int substeps = std::clamp(static_cast<int>(std::ceil(reach)),
                                            static_cast<int>(clock.substeps), 256);
            const double dt = clock.frameDt / substeps;
            Vec3 p = pos[i];
            for (int k = 0; k < substeps; ++k) {
                const double t = t0 + dt * k;
                p = flow::rk4Step(
                    p, dt, [&](const Vec3& x) { return k == 0 ? vel[i] : field(x, t); },
                    [&](const Vec3& x) { return field(x, t + 0.5 * dt); },
                    [&](const Vec3& x) { return field(x, t + dt); });
            }
            pos[i] = p;
            store(i, field(p, t0 + clock.frameDt));
        });
        sink(Frame{clock.frameDt * static_cast<double>(frame), xyz, velOut});
        if (options.progress) options.progress(frame + 1, options.steps);
    }

    char detail[160];
    std::snprintf(detail, sizeof detail,
                  "sphere: centre (0, 0, %.2f), radius %.2f; nozzles at (+-%.2f, 0, 0) and "
                  "(0, +-%.2f, 0)",
                  kSeedZ, kSeedRadius, kNozzle, kNozzle);
    return {"sphere", 4.0 / 3.0 * kPi * kSeedRadius * kSeedRadius * kSeedRadius, detail};
}

}  // namespace plume::demo
