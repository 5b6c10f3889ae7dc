// SPDX-License-Identifier: MIT
// The dam-break demo: tracers seeded near the water front of a collapsing column, carried by
// the velocity field of a cached weakly compressible SPH run (docs/demos/dambreak.md).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <vector>

#include "Generators.h"
#include "SphField.h"
#include "SphModel.h"
#include "plume/Error.h"

namespace plume::demo {
namespace {

// The seed sphere is centred on the column's front face; with these values it stays clear
// of the floor and the column top, so only the face and the tank's side walls cut it.
constexpr double kSeedRadius = 0.15;
constexpr double kSeedHeight = 0.2;
// Below this SPH weight (about 1 in the water, 0.5 at the surface) a tracer is in the air.
constexpr double kAirWeight = 0.05;

/// splitmix64 (Steele, Lea, Flood 2014): tiny, and the same numbers on every platform.
class SplitMix64 {
  public:
    explicit SplitMix64(std::uint64_t seed) : mState(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (mState += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    /// Uniform in [0, 1), 53 bits.
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  private:
    std::uint64_t mState;
};

struct Tracer {
    double x[3];
    double v[3];
    double weight;  // SPH weight at x, tells water from air
};

/// One integration substep, all inside the SPH frame interval [t_frame, t_frame+1].
struct Substep {
    std::size_t frame;
    double s0, s1;  // start and end as fractions of the interval
    double dt;
};

SeedRegion seedRegion(const SphParams& p) {
    // Sphere minus the two caps beyond the side walls, halved by the front face through its
    // centre: V = (4/3 pi R^3 - 2 pi k^2 (3R - k) / 3) / 2 with cap height k.
    const double r = kSeedRadius, k = std::max(0.0, r - 0.5 * p.tankY);
    const double volume = 0.5 * (4.0 / 3.0 * std::numbers::pi * r * r * r -
                                 2.0 * std::numbers::pi * k * k * (3.0 * r - k) / 3.0);
    char detail[256];
    std::snprintf(detail, sizeof detail,
                  "sphere centre (%g, %g, %g) m, radius %g m, on the front face of the "
                  "%g x %g x %g m water column: its water half (x <= %g) between the tank "
                  "walls y = 0 and y = %g",
                  p.columnX, 0.5 * p.tankY, kSeedHeight, r, p.columnX, p.tankY, p.columnZ,
                  p.columnX, p.tankY);
    return {"sphere", volume, detail};
}

std::vector<Tracer> seedTracers(const SphParams& p, std::size_t count, std::uint64_t seed) {
    const double r = kSeedRadius, centre[3] = {p.columnX, 0.5 * p.tankY, kSeedHeight};
    const double lo[3] = {centre[0] - r, std::max(0.0, centre[1] - r), centre[2] - r};
    const double hi[3] = {centre[0], std::min(p.tankY, centre[1] + r), centre[2] + r};
    SplitMix64 random(seed);
    std::vector<Tracer> tracers;
    tracers.reserve(count);
    // Rejection from the region's bounding box keeps the density uniform.
    while (tracers.size() < count) {
        Tracer t{};
        double d2 = 0.0;
        for (int a = 0; a < 3; ++a) {
            t.x[a] = lo[a] + (hi[a] - lo[a]) * random.uniform();
            d2 += (t.x[a] - centre[a]) * (t.x[a] - centre[a]);
        }
        if (d2 <= r * r) tracers.push_back(t);
    }
    // Neighbouring rows then start in the same grid cells, which keeps the field samples of a
    // pass over the tracers in cache; the stable sort keeps the order a function of the seed.
    const auto cell = [&](const Tracer& t) {
        std::int64_t key = 0;
        for (int a = 2; a >= 0; --a)
            key = key * 1024 + static_cast<std::int64_t>(std::floor(t.x[a] / p.spacing));
        return key;
    };
    std::stable_sort(tracers.begin(), tracers.end(),
                     [&](const Tracer& a, const Tracer& b) { return cell(a) < cell(b); });
    return tracers;
}

/// Substeps from time a to b: split at the SPH frames (the field is linear in time between
/// them) and at most one frame interval long.
std::vector<Substep> substeps(const SphParams& p, double a, double b) {
    const double interval = p.duration / static_cast<double>(p.frames - 1);
    const double tolerance = 1e-9 * interval;
    std::vector<Substep> out;
    auto frame = static_cast<std::size_t>(std::floor(a / interval + 1e-9));
    frame = std::min<std::size_t>(frame, p.frames - 2);
    for (double t = a; t < b - tolerance; ++frame) {
        const double end = std::min(b, p.frameTime(frame + 1));
        if (end - t > tolerance) {
            const double start = p.frameTime(frame);
            out.push_back({frame, (t - start) / interval, (end - start) / interval, end - t});
        }
        t = end;
    }
    return out;
}

void clampToTank(const SphParams& p, Tracer& t) {
    const auto tank = p.tank();
    for (int a = 0; a < 3; ++a) {
        if (t.x[a] >= 0.0 && t.x[a] <= tank[a]) continue;
        t.x[a] = std::clamp(t.x[a], 0.0, tank[a]);
        t.v[a] = 0.0;
    }
}

/// RK4 through the field while in the water; ballistic under gravity while in the air.
/// `middle` and `end` are the field at the middle and the end of the substep.
void advance(const SphParams& p, const SphField::Snapshot& middle, const SphField::Snapshot& end,
             double dt, Tracer& t) {
    if (t.weight >= kAirWeight) {
        const double* k1 = t.v;
        double k2[3], k3[3], k4[3];
        const auto stage = [&](const SphField::Snapshot& field, const double* from, double h,
                               double* k) {
            double y[3];
            for (int a = 0; a < 3; ++a) y[a] = t.x[a] + h * from[a];
            const SphField::Sample sample = field.sample(y);
            // A stage that pokes out of the water keeps the start velocity.
            for (int a = 0; a < 3; ++a)
                k[a] = sample.weight >= kAirWeight ? sample.velocity[a] : k1[a];
        };
        stage(middle, k1, 0.5 * dt, k2);
        stage(middle, k2, 0.5 * dt, k3);
        stage(end, k3, dt, k4);
        for (int a = 0; a < 3; ++a)
            t.x[a] += dt / 6.0 * (k1[a] + 2.0 * k2[a] + 2.0 * k3[a] + k4[a]);
    } else {
        for (int a = 0; a < 3; ++a) t.x[a] += dt * t.v[a];
        t.x[2] -= 0.5 * p.gravity * dt * dt;
        t.v[2] -= p.gravity * dt;
    }
    clampToTank(p, t);
    const SphField::Sample sample = end.sample(t.x);
    t.weight = sample.weight;
    // Leaving the water, a tracer flies on with the velocity it last had there.
    if (sample.weight >= kAirWeight)
        for (int a = 0; a < 3; ++a) t.v[a] = sample.velocity[a];
}

}  // namespace

SeedRegion generateDamBreak(const DemoOptions& options, const FrameSink& sink) {
    if (options.particles == 0 || options.steps == 0)
        throw plume::Error("demo 'dambreak': particles and steps must be positive");
    if (options.cacheDir.empty()) throw plume::Error("demo 'dambreak': no cache folder given");
    const SphParams params;
    const SeedRegion region = seedRegion(params);
    const SphFrames frames = loadOrRunSph(params, options.cacheDir);
    SphField field(params, frames);

    const std::size_t n = options.particles, steps = options.steps;
    std::vector<Tracer> tracers = seedTracers(params, n, options.seed);
    std::vector<float> xyz(3 * n), velocity(3 * n);
    // One pass over the tracers per substep: the two snapshots it samples stay in cache.
    SphField::Snapshot middle, end;
    field.prepare(0, 1);
    field.blend(0, 0.0, end);
    for (Tracer& t : tracers) t.weight = end.sample(t.x).weight;
    double previous = 0.0;
    for (std::size_t k = 0; k < steps; ++k) {
        const double time =
            steps > 1 ? params.duration * static_cast<double>(k) / static_cast<double>(steps - 1)
                      : 0.0;
        for (const Substep& step : substeps(params, previous, time)) {
            field.prepare(step.frame, step.frame + 1);
            field.blend(step.frame, 0.5 * (step.s0 + step.s1), middle);
            field.blend(step.frame, step.s1, end);
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](auto range) {
                for (std::size_t i = range.begin(); i != range.end(); ++i)
                    advance(params, middle, end, step.dt, tracers[i]);
            });
        }
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](auto range) {
            for (std::size_t i = range.begin(); i != range.end(); ++i)
                for (int a = 0; a < 3; ++a) {
                    xyz[3 * i + a] = static_cast<float>(tracers[i].x[a]);
                    velocity[3 * i + a] = static_cast<float>(tracers[i].v[a]);
                }
        });
        sink(Frame{time, xyz, velocity});
        if (options.progress) options.progress(k + 1, steps);
        previous = time;
    }
    return region;
}

}  // namespace plume::demo
