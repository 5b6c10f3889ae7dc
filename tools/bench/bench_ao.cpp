// SPDX-License-Identifier: MIT
// Ambient occlusion (issue 8): our density-grid obscurance (kernels/Occlusion.h) for a 1M-particle
// step, with and without the density bake it needs, memory per step and per particle, against a
// peer in the same run: the true ambient occlusion of the sphere geometry itself (cosine-weighted
// hemisphere rays from points spread over each sphere's surface, against the actual spheres),
// brute force on a random subset, timed and extrapolated to every particle. The same subset is the
// accuracy reference for the samples sweep (docs/ACCURACY.md): Pearson correlation, rms after
// the best affine fit, Spearman rank correlation, and the plain rms (our A is calibrated: no fit).
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <numeric>
#include <random>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include <CLI/CLI.hpp>

#include "BenchCommon.h"
#include "plume/Error.h"
#include "plume/demo/Demo.h"
#include "plume/kernels/Kde.h"
#include "plume/kernels/Occlusion.h"

namespace {

using namespace plume::kernels;

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

struct Cloud {
    std::vector<float> xyz;
    double seedVolume = 0;
    std::string detail;
    std::size_t count() const { return xyz.size() / 3; }
};

// The last frame of the jet demo (in memory, not written), or a ball of uniform random points.
Cloud makeCloud(const std::string& input, std::size_t n, std::size_t steps) {
    Cloud c;
    if (input == "ball") {
        std::mt19937_64 rng(3);
        std::uniform_real_distribution<float> u(-1.f, 1.f);
        while (c.xyz.size() < 3 * n) {
            const float x = u(rng), y = u(rng), z = u(rng);
            if (x * x + y * y + z * z <= 1.f) c.xyz.insert(c.xyz.end(), {x, y, z});
        }
        c.seedVolume = 4.0 / 3.0 * std::numbers::pi;
        c.detail = "uniform random in a unit ball";
        return c;
    }
    double time = 0;
    const auto seed = plume::demo::generate(input, {.particles = n, .steps = steps, .seed = 1},
                                            [&](const plume::demo::Frame& f) {
                                                c.xyz.assign(f.xyz.begin(), f.xyz.end());
                                                time = f.time;
                                            });
    c.seedVolume = seed.volume;
    char text[160];
    std::snprintf(text, sizeof text, "demo '%s', last of %zu steps (t = %.3g)", input.c_str(),
                  steps, time);
    c.detail = text;
    return c;
}

// ---- the peer: true AO of the spheres --------------------------------------------------------

/// Spheres hashed into cells of side `cell`, for gathering the neighbours within reach.
class SphereHash {
  public:
    SphereHash(const std::vector<float>& xyz, double cell) : mXyz(xyz), mCell(cell) {
        for (std::uint32_t i = 0; i < xyz.size() / 3; ++i) mCells[key(&xyz[3 * i])].push_back(i);
    }
    template <class F>
    void near(const float* c, F f) const {
        const std::int64_t cx = coord(c[0]), cy = coord(c[1]), cz = coord(c[2]);
        for (std::int64_t dx = -1; dx <= 1; ++dx)
            for (std::int64_t dy = -1; dy <= 1; ++dy)
                for (std::int64_t dz = -1; dz <= 1; ++dz) {
                    const auto it = mCells.find(pack(cx + dx, cy + dy, cz + dz));
                    if (it == mCells.end()) continue;
                    for (const std::uint32_t j : it->second) f(j);
                }
    }

  private:
    std::int64_t coord(float v) const { return std::int64_t(std::floor(v / mCell)); }
    static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
        return (std::uint64_t(x & 0x1FFFFF) << 42) | (std::uint64_t(y & 0x1FFFFF) << 21) |
               std::uint64_t(z & 0x1FFFFF);
    }
    std::uint64_t key(const float* p) const { return pack(coord(p[0]), coord(p[1]), coord(p[2])); }
    const std::vector<float>& mXyz;
    double mCell;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> mCells;
};

/// The fraction of `rays` rays that hit another sphere within `D`: each ray starts on particle
/// i's sphere (radius a) at a point uniform over its surface, direction cosine-weighted about
/// the outward normal there. The true (distance-limited) ambient occlusion of the geometry,
/// averaged over the sphere's surface.
double trueOcclusion(const std::vector<float>& xyz, const SphereHash& hash, std::uint32_t i,
                     double a, double D, int rays, std::mt19937_64& rng) {
    const double cx = xyz[3 * i], cy = xyz[3 * i + 1], cz = xyz[3 * i + 2];
    std::vector<std::array<double, 3>> cand;
    const double reach = D + 2 * a;
    hash.near(&xyz[3 * i], [&](std::uint32_t j) {
        if (j == i) return;
        const double dx = xyz[3 * j] - cx, dy = xyz[3 * j + 1] - cy, dz = xyz[3 * j + 2] - cz;
        if (dx * dx + dy * dy + dz * dz < reach * reach) cand.push_back({dx, dy, dz});
    });
    std::uniform_real_distribution<double> u(0, 1);
    int hits = 0;
    for (int r = 0; r < rays; ++r) {
        // Uniform normal, then a cosine-weighted direction about it (Malley).
        const double z = 1 - 2 * u(rng), s = std::sqrt(std::max(0.0, 1 - z * z)),
                     phi = 2 * std::numbers::pi * u(rng);
        const double n[3] = {s * std::cos(phi), s * std::sin(phi), z};
        const double t[3] = {std::abs(n[0]) < 0.9 ? 1.0 : 0.0, std::abs(n[0]) < 0.9 ? 0.0 : 1.0,
                             0.0};
        double b1[3] = {n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2],
                        n[0] * t[1] - n[1] * t[0]};
        const double l = std::sqrt(b1[0] * b1[0] + b1[1] * b1[1] + b1[2] * b1[2]);
        for (double& v : b1) v /= l;
        const double b2[3] = {n[1] * b1[2] - n[2] * b1[1], n[2] * b1[0] - n[0] * b1[2],
                              n[0] * b1[1] - n[1] * b1[0]};
        const double rr = std::sqrt(u(rng)), ph = 2 * std::numbers::pi * u(rng);
        const double lx = rr * std::cos(ph), ly = rr * std::sin(ph),
                     lz = std::sqrt(std::max(0.0, 1 - rr * rr));
        double d[3];
        for (int k = 0; k < 3; ++k) d[k] = lx * b1[k] + ly * b2[k] + lz * n[k];
        const double o[3] = {a * n[0], a * n[1], a * n[2]};
        for (const auto& c : cand) {
            const double oc[3] = {o[0] - c[0], o[1] - c[1], o[2] - c[2]};
            const double bq = oc[0] * d[0] + oc[1] * d[1] + oc[2] * d[2];
            const double cq = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - a * a;
            if (cq < 0) {  // the start lies inside an overlapping neighbour: blocked
                ++hits;
                break;
            }
            const double disc = bq * bq - cq;
            if (disc < 0) continue;
            const double th = -bq - std::sqrt(disc);
            if (th > 0 && th < D) {
                ++hits;
                break;
            }
        }
    }
    return double(hits) / rays;
}

// ---- statistics ---------------------------------------------------------------------------------

struct Errors {
    double pearson = 0, rmsAffine = 0, spearman = 0, rms = 0;
};

std::vector<double> ranks(const std::vector<double>& v) {
    std::vector<std::size_t> idx(v.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
    std::vector<double> r(v.size());
    for (std::size_t k = 0; k < idx.size();) {  // ties share their mean rank
        std::size_t e = k;
        while (e + 1 < idx.size() && v[idx[e + 1]] == v[idx[k]]) ++e;
        for (std::size_t m = k; m <= e; ++m) r[idx[m]] = 0.5 * double(k + e);
        k = e + 1;
    }
    return r;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
    const double n = double(a.size());
    const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n,
                 mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
    double sab = 0, saa = 0, sbb = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma),
            sbb += (b[i] - mb) * (b[i] - mb);
    return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0;
}

Errors compare(const std::vector<double>& est, const std::vector<double>& ref) {
    Errors e;
    const double n = double(est.size());
    e.pearson = pearson(est, ref);
    e.spearman = pearson(ranks(est), ranks(ref));
    const double me = std::accumulate(est.begin(), est.end(), 0.0) / n,
                 mr = std::accumulate(ref.begin(), ref.end(), 0.0) / n;
    double see = 0, ser = 0;
    for (std::size_t i = 0; i < est.size(); ++i)
        see += (est[i] - me) * (est[i] - me), ser += (est[i] - me) * (ref[i] - mr);
    const double slope = see > 0 ? ser / see : 0, icpt = mr - slope * me;
    double ra = 0, r = 0;
    for (std::size_t i = 0; i < est.size(); ++i) {
        const double f = slope * est[i] + icpt - ref[i];
        ra += f * f, r += (est[i] - ref[i]) * (est[i] - ref[i]);
    }
    e.rmsAffine = std::sqrt(ra / n), e.rms = std::sqrt(r / n);
    return e;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"plume_bench_ao: ambient occlusion from the density vs ray-traced sphere AO"};
    std::string input = "jet";
    std::size_t n = 1000000, steps = 30, subset = 2000;
    int refRays = 256, peerRays = 64, samples = 16;
    double k = 12, distanceR = 1.0, radiusR0 = 0.5;
    std::string sweep = "4,8,16,32,64,128";
    bool quick = false;
    app.add_option("--input", input, "jet (the demo's last frame), karman, dambreak, or ball")
        ->capture_default_str();
    app.add_option("-n,--particles", n, "Particles")->capture_default_str();
    app.add_option("--steps", steps, "Demo steps to run (the last frame is used)")
        ->capture_default_str();
    app.add_option("--subset", subset, "Particles of the ray-traced reference")
        ->capture_default_str();
    app.add_option("--ref-rays", refRays, "Rays per particle of the accuracy reference")
        ->capture_default_str();
    app.add_option("--peer-rays", peerRays, "Rays per particle of the timed peer")
        ->capture_default_str();
    app.add_option("--samples", samples, "Directions of the timed AO bake")->capture_default_str();
    app.add_option("--sweep", sweep, "Directions of the accuracy sweep")->capture_default_str();
    app.add_option("--distance", distanceR, "AO distance, in kernel radii r")
        ->capture_default_str();
    app.add_option("--sphere-radius", radiusR0, "Sphere radius, in r0 (r = k r0)")
        ->capture_default_str();
    app.add_flag("--quick", quick, "Smoke run: 20000 particles of a ball, 100 reference particles");
    CLI11_PARSE(app, argc, argv);
    if (quick) input = "ball", n = 20000, subset = 100, refRays = 64, peerRays = 32, sweep = "4,16";
    try {
        std::printf("plume_bench_ao: %zu particles (%s), k = %g, %u hardware threads, load %s\n", n,
                    input.c_str(), k, std::thread::hardware_concurrency(),
                    plume::bench::loadAverage().c_str());
        double t0 = now();
        const Cloud cloud = makeCloud(input, n, steps);
        std::printf("input: %s, %zu particles, seed volume %.4g (made in %.1f s)\n",
                    cloud.detail.c_str(), cloud.count(), cloud.seedVolume, now() - t0);
        const double r = kernelRadius(cloud.seedVolume, cloud.count(), k), r0 = r / k;
        const double a = radiusR0 * r0, D = distanceR * r;
        const double sigma = sphereExtinction(r, a);
        std::printf(
            "r = %.5g, r0 = %.5g, sphere radius a = %.5g (%.2g r0), AO distance D = %.5g (%.2g "
            "r)\n\n",
            r, r0, a, radiusR0, D, distanceR);

        // (1) volume mode: the density at h = r/4 is already baked; AO at 2h from it.
        auto best = [](int runs, auto f) {
            double b = 1e30;
            for (int i = 0; i < runs; ++i) {
                const double s = now();
                f();
                b = std::min(b, now() - s);
            }
            return b;
        };
        KdeBlocks dens;
        const double tDensity = best(2, [&] { dens = bakeBinned(cloud.xyz, {r, r / 4, false}); });
        const GridFrame frame{{0, 0, 0}, r / 4};
        OcclusionSettings s{samples, D, sigma, 2};
        OcclusionGrid ao;
        const double tAo = best(3, [&] { ao = bakeOcclusion(dens, frame, s); });
        // (2) sphere mode: nothing baked; a density at h = r/2 for the AO alone, coarsen 1.
        KdeBlocks dens2;
        OcclusionGrid ao2;
        const double tDensity2 = best(2, [&] { dens2 = bakeBinned(cloud.xyz, {r, r / 2, false}); });
        const GridFrame frame2{{0, 0, 0}, r / 2};
        const OcclusionSettings s2{samples, D, sigma, 1};
        const double tAo2 = best(3, [&] { ao2 = bakeOcclusion(dens2, frame2, s2); });
        std::vector<std::uint8_t> perParticle(cloud.count());
        const double tSample = best(3, [&] {
            occlusionAtPoints(ao2, {0, 0, 0}, cloud.xyz, perParticle);
        });

        // (3) the peer: true sphere AO on a subset, timed, extrapolated to all particles.
        const SphereHash hash(cloud.xyz, D + 2 * a);
        std::vector<std::uint32_t> pick(cloud.count());
        std::iota(pick.begin(), pick.end(), 0u);
        std::mt19937_64 rng(11);
        std::shuffle(pick.begin(), pick.end(), rng);
        pick.resize(std::min(subset, pick.size()));
        auto traceAll = [&](int rays, std::vector<double>& out, std::uint64_t seed) {
            out.assign(pick.size(), 0);
            tbb::parallel_for(std::size_t(0), pick.size(), [&](std::size_t p) {
                std::mt19937_64 local(seed + p);
                out[p] = trueOcclusion(cloud.xyz, hash, pick[p], a, D, rays, local);
            });
        };
        std::vector<double> peer, ref;
        t0 = now();
        traceAll(peerRays, peer, 1000);
        const double tPeer = now() - t0;
        const double tPeerAll = tPeer / double(pick.size()) * double(cloud.count());
        t0 = now();
        traceAll(refRays, ref, 1u << 30);
        const double tRef = now() - t0;

        const double densBytes =
            double(dens.density.size() * sizeof(float) + dens.origins.size() * 12);
        std::printf("%-52s %9s %9s %12s %10s\n", "row", "s", "x peer", "bytes", "B/particle");
        auto row = [&](const char* name, double sec, double bytes) {
            std::printf("%-52s %9.3f %9.1f %12.0f %10.3f\n", name, sec, tPeerAll / sec, bytes,
                        bytes / double(cloud.count()));
        };
        row("density bake h = r/4 (volume scene's own)", tDensity, densBytes);
        row("AO from it, voxel r/2 (volume mode)", tAo, double(ao.bytes()));
        row("density bake h = r/2 for AO only (sphere mode)", tDensity2,
            double(dens2.density.size() * sizeof(float) + dens2.origins.size() * 12));
        row("AO from it, voxel r/2", tAo2, double(ao2.bytes()));
        row("per-particle AO (sample at centres, uint8)", tSample, double(perParticle.size()));
        row("sphere mode total: bake + AO + per-particle", tDensity2 + tAo2 + tSample,
            double(perParticle.size()));
        std::printf("%-52s %9.3f %9s %12s %10s   (%zu particles x %d rays: %.3f s, extrapolated)\n",
                    "peer: ray-traced sphere AO, all particles", tPeerAll, "1.0", "-", "-",
                    pick.size(), peerRays, tPeer);
        std::printf("%-52s %9s %9s %12.0f %10.0f\n",
                    "paper (second): per-particle AO, 20 processors", "1.5e3-4.3e4", "",
                    256.0 * double(cloud.count()), 256.0);
        std::printf(
            "AO voxels computed %zu (voxel r/2) vs density active voxels %zu at r/4: %.1f %% of "
            "the voxels, "
            "grid %.1f %% of the density's bytes\n",
            ao.computedVoxels, dens.activeVoxels,
            100.0 * double(ao.computedVoxels) / double(std::max<std::size_t>(1, dens.activeVoxels)),
            100.0 * double(ao.bytes()) / densBytes);
        std::printf("reference: %zu particles x %d rays in %.2f s; peak RSS %.0f MiB; load %s\n\n",
                    pick.size(), refRays, tRef, plume::bench::peakRssMiB(),
                    plume::bench::loadAverage().c_str());

        // (4) accuracy sweep against the reference (docs/ACCURACY.md).
        std::printf(
            "accuracy vs the ray-traced sphere AO (%zu particles, %d rays each; reference mean "
            "%.3f)\n",
            pick.size(), refRays,
            std::accumulate(ref.begin(), ref.end(), 0.0) / double(ref.size()));
        std::printf("%-36s %8s %8s %8s %8s %8s %9s\n", "estimator", "samples", "pearson", "rms fit",
                    "spearman", "rms", "AO s");
        auto report = [&](const char* name, int K, const std::vector<double>& est, double sec) {
            const Errors e = compare(est, ref);
            std::printf("%-36s %8d %8.3f %8.4f %8.3f %8.4f %9.3f\n", name, K, e.pearson,
                        e.rmsAffine, e.spearman, e.rms, sec);
        };
        // The peer with fewer rays (independent seeds): its own noise against the reference.
        report("peer: ray-traced spheres", peerRays, peer, tPeerAll);
        for (std::size_t pos = 0; pos < sweep.size();) {
            const std::size_t comma = std::min(sweep.find(',', pos), sweep.size());
            const int K = std::stoi(sweep.substr(pos, comma - pos));
            pos = comma + 1;
            for (const int c : {2, 1}) {
                const KdeBlocks& d = c == 2 ? dens : dens2;
                const GridFrame& f = c == 2 ? frame : frame2;
                OcclusionGrid g;
                const double sec = best(1, [&] { g = bakeOcclusion(d, f, {K, D, sigma, c}); });
                std::vector<double> est(pick.size());
                for (std::size_t p = 0; p < pick.size(); ++p) {
                    const float* q = &cloud.xyz[3 * pick[p]];
                    est[p] = occlusionAt(g, {q[0], q[1], q[2]});
                }
                report(
                    c == 2 ? "density r/4 -> AO r/2 (volume)" : "density r/2 -> AO r/2 (spheres)",
                    K, est, sec);
            }
        }
        std::printf("peak RSS %.0f MiB, load %s\n", plume::bench::peakRssMiB(),
                    plume::bench::loadAverage().c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "plume_bench_ao: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
