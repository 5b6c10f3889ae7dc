// SPDX-License-Identifier: MIT
// Synthetic benchmark flow (not a simulation): particles in a torus, seeded in clumps on a
// uniform background, carried by a steady differential swirl whose trajectories are closed
// form. Particle i's state at step k is a function of (seed, i, k) alone, so any slab of any
// step is computed on its own, in parallel, with no integration and no per-particle state:
// 1e7-1e8 particles per step cost what writing them costs. See docs/demos/synthetic.md.
#include "Synthetic.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>
#include <vector>

#include "Generators.h"
#include "plume/ingest/H5PartWriter.h"

namespace plume::demo {

namespace {

constexpr double kMajor = 1.0;       // torus: ring radius...
constexpr double kMinor = 0.35;      // ...and tube radius
constexpr int kClumps = 12;          // Gaussian clumps along the ring
constexpr double kClumpShare = 0.7;  // of the particles; the rest fill the tube uniformly
constexpr double kClumpSigma = 0.06;
constexpr double kStepTime = 0.05;  // time between steps
constexpr double kTwoPi = 6.283185307179586;

std::uint64_t splitmix(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

// Particle i's invariant state: tube radius s, start angles, and its two angular rates.
struct Seed {
    float s, phi0, psi0, rateT, rateP;
};

Seed seedOf(std::uint64_t seed, std::uint64_t i) {
    const std::uint64_t h1 = splitmix(seed * 0x632be59bd9b4e019ull + i);
    const std::uint64_t h2 = splitmix(h1);
    auto unit = [](std::uint64_t bits) { return float(bits & 0xffffff) / float(1 << 24); };
    const float u[6] = {unit(h1),      unit(h1 >> 24), unit(h1 >> 48 | h2 << 16),
                        unit(h2 >> 8), unit(h2 >> 32), unit(h2 >> 40)};
    Seed p{};
    if (u[0] < kClumpShare) {  // a clump: approximately normal offsets (sum of three uniforms)
        const int c = int(u[1] * kClumps) % kClumps;
        const float g1 = (u[2] + u[3] + u[4] - 1.5f) * 2.0f, g2 = (u[5] + u[2] - 1.0f) * 2.4f;
        p.phi0 = float(kTwoPi * (c + 0.5) / kClumps + kClumpSigma / kMajor * 2.0 * g1);
        const float ds = float(kClumpSigma) * g2, dz = float(kClumpSigma) * (u[3] - u[4]) * 2.4f;
        const float cs = float(kMinor) * (0.3f + 0.4f * float((c * 7) % kClumps) / kClumps);
        p.s = std::min(float(kMinor), std::sqrt((cs + ds) * (cs + ds) + dz * dz));
        p.psi0 = std::atan2(dz, cs + ds) + float(kTwoPi) * float(c % 3) / 3.0f;
    } else {  // uniform over the tube's cross-section and the ring
        p.s = float(kMinor) * std::sqrt(u[1]);
        p.phi0 = float(kTwoPi) * u[2];
        p.psi0 = float(kTwoPi) * u[3];
    }
    const float r = p.s / float(kMinor);
    p.rateT = 0.5f + 1.5f * r;           // the outer shells of the tube go round faster: shear
    p.rateP = 2.0f * (1.0f - 0.6f * r);  // and the tube turns over, faster at its core
    return p;
}

}  // namespace

void syntheticRows(std::uint64_t seed, std::size_t step, std::size_t first, std::size_t n, float* x,
                   float* y, float* z, float* vx, float* vy, float* vz) {
    const float t = float(double(step) * kStepTime);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const auto& r) {
        for (std::size_t k = r.begin(); k < r.end(); ++k) {
            const Seed p = seedOf(seed, first + k);
            const float phi = p.phi0 + p.rateT * t, psi = p.psi0 + p.rateP * t;
            const float cf = std::cos(phi), sf = std::sin(phi), cp = std::cos(psi),
                        sp = std::sin(psi);
            const float rho = float(kMajor) + p.s * cp;
            x[k] = rho * cf, y[k] = rho * sf, z[k] = p.s * sp;
            if (!vx) continue;
            // d/dt of the position: toroidal rate * rho * e_phi + poloidal rate * s * e_psi.
            const float wt = p.rateT * rho, wp = p.rateP * p.s;
            vx[k] = -wt * sf - wp * sp * cf, vy[k] = wt * cf - wp * sp * sf, vz[k] = wp * cp;
        }
    });
}

SeedRegion syntheticSeedRegion() {
    char detail[160];
    std::snprintf(detail, sizeof detail,
                  "torus about the z axis: ring radius %.2f, tube radius %.2f", kMajor, kMinor);
    return {"torus", 2.0 * (kTwoPi / 2) * (kTwoPi / 2) * kMajor * kMinor * kMinor, detail};
}

SeedRegion generateSynthetic(const DemoOptions& options, const FrameSink& sink) {
    const std::size_t n = options.particles;
    std::vector<float> cols(6 * n), xyz(3 * n), vel(3 * n);
    for (std::size_t k = 0; k < options.steps; ++k) {
        float* c = cols.data();
        syntheticRows(options.seed, k, 0, n, c, c + n, c + 2 * n, c + 3 * n, c + 4 * n, c + 5 * n);
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t a = 0; a < 3; ++a)
                xyz[3 * i + a] = c[a * n + i], vel[3 * i + a] = c[(3 + a) * n + i];
        sink({double(k) * kStepTime, xyz, vel});
        if (options.progress) options.progress(k + 1, options.steps);
    }
    return syntheticSeedRegion();
}

SyntheticStats writeSynthetic(const DemoOptions& options, ingest::H5PartWriter& writer) {
    const std::size_t n = options.particles;
    const std::size_t slab = std::min<std::size_t>(n, std::size_t(1) << 22);  // 4 Mi rows
    const bool velocity = options.velocity;
    const std::size_t width = velocity ? 6 : 3;
    std::vector<ingest::H5PartWriter::Column> columns = {{"x"}, {"y"}, {"z"}, {"id", true}};
    if (velocity)
        for (const char* v : {"velocity_0", "velocity_1", "velocity_2"}) columns.push_back({v});
    // Two slab buffers: the next slab is computed (TBB) while this one is written (HDF5).
    std::vector<float> buf[2] = {std::vector<float>(width * slab),
                                 std::vector<float>(width * slab)};
    std::vector<std::int64_t> ids(slab);
    auto compute = [&](int b, std::size_t step, std::size_t first, std::size_t m) {
        float* c = buf[b].data();
        syntheticRows(options.seed, step, first, m, c, c + slab, c + 2 * slab,
                      velocity ? c + 3 * slab : nullptr, c + 4 * slab, c + 5 * slab);
    };
    struct Job {
        std::size_t step, first, rows;
    };
    std::vector<Job> jobs;
    for (std::size_t k = 0; k < options.steps; ++k)
        for (std::size_t first = 0; first < n; first += slab)
            jobs.push_back({k, first, std::min(slab, n - first)});
    SyntheticStats stats;
    if (!jobs.empty()) compute(0, jobs[0].step, jobs[0].first, jobs[0].rows);
    for (std::size_t j = 0; j < jobs.size(); ++j) {
        const Job& job = jobs[j];
        const int b = int(j % 2);
        std::future<void> next;
        if (j + 1 < jobs.size())
            next = std::async(std::launch::async, compute, 1 - b, jobs[j + 1].step,
                              jobs[j + 1].first, jobs[j + 1].rows);
        if (job.first == 0) writer.beginStep(job.step, double(job.step) * kStepTime, n, columns);
        const float* c = buf[b].data();
        for (std::size_t a = 0; a < width; ++a)
            writer.writeRows(a < 3 ? a : a + 1, job.first,
                             std::span<const float>(c + a * slab, job.rows));
        for (std::size_t i = 0; i < job.rows; ++i) ids[i] = std::int64_t(job.first + i);
        writer.writeRows(3, job.first, std::span<const std::int64_t>(ids.data(), job.rows));
        stats.bytes += double(job.rows) * double(4 * width + 8);
        if (next.valid()) next.get();
        if (options.progress && job.first + job.rows >= n)
            options.progress(job.step + 1, options.steps);
    }
    return stats;
}

}  // namespace plume::demo
