// SPDX-License-Identifier: MIT
// What accuracy costs in time, for the bake's knobs: voxel size, storage precision (float vs
// half) and the gradient (analytic, baked, vs central differences of the density in the
// renderer). Errors are against eq. 1 and 2 evaluated in float64 at random points of the
// active region, sampled from the grids the way the renderer samples them (trilinear).
#include <openvdb/io/File.h>

#include <CLI/CLI.hpp>
#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <unordered_map>

#include "plume/Bytes.h"
#include "plume/cache/VdbGrids.h"
#include "plume/demo/Demo.h"
#include "plume/kernels/Bake.h"
#include "plume/kernels/Kde.h"

using namespace plume;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Trilinear sampling of baked blocks, as the raycaster does (voxel centres at i * h).
class Sampler {
  public:
    Sampler(const kernels::KdeBlocks& b, double h) : mB(b), mH(h) {
        for (std::size_t i = 0; i < b.blockCount(); ++i)
            mIndex[key(b.origins[i][0], b.origins[i][1], b.origins[i][2])] = i;
    }
    // Component c: 0 density, 1..3 gradient.
    double voxel(int i, int j, int k, int c) const {
        const auto it = mIndex.find(key(i & ~7, j & ~7, k & ~7));
        if (it == mIndex.end()) return 0;
        const std::size_t v = std::size_t(((i & 7) << 6) | ((j & 7) << 3) | (k & 7));
        const std::size_t b = it->second;
        return c == 0 ? mB.density[b * 512 + v]
                      : mB.gradient[3 * (b * 512 + v) + std::size_t(c - 1)];
    }
    double sample(const double* p, int c) const {
        const double u[3] = {p[0] / mH, p[1] / mH, p[2] / mH};
        const int i0[3] = {int(std::floor(u[0])), int(std::floor(u[1])), int(std::floor(u[2]))};
        const double f[3] = {u[0] - i0[0], u[1] - i0[1], u[2] - i0[2]};
        double s = 0;
        for (int corner = 0; corner < 8; ++corner) {
            const int a = corner >> 2 & 1, b = corner >> 1 & 1, d = corner & 1;
            const double w = (a ? f[0] : 1 - f[0]) * (b ? f[1] : 1 - f[1]) * (d ? f[2] : 1 - f[2]);
            s += w * voxel(i0[0] + a, i0[1] + b, i0[2] + d, c);
        }
        return s;
    }

  private:
    static std::uint64_t key(int i, int j, int k) {
        return (std::uint64_t(std::uint32_t(i)) << 42) ^ (std::uint64_t(std::uint32_t(j)) << 21) ^
               std::uint32_t(k);
    }
    const kernels::KdeBlocks& mB;
    double mH;
    std::unordered_map<std::uint64_t, std::size_t> mIndex;
};

struct Errors {
    double rhoMax = 0, rhoRms = 0, gradMax = 0, gradRms = 0;
};

// Errors of `grid` against the exact values, relative to the exact maxima over the points.
Errors compare(const std::vector<double>& points, const std::vector<double>& rho,
               const std::vector<double>& grad, const std::function<double(const double*)>& rhoAt,
               const std::function<void(const double*, double*)>& gradAt) {
    const std::size_t m = rho.size();
    double rhoPeak = 0, gradPeak = 0;
    for (std::size_t i = 0; i < m; ++i) {
        rhoPeak = std::max(rhoPeak, rho[i]);
        gradPeak = std::max(gradPeak, std::hypot(grad[3 * i], grad[3 * i + 1], grad[3 * i + 2]));
    }
    Errors e;
    for (std::size_t i = 0; i < m; ++i) {
        const double d = std::abs(rhoAt(&points[3 * i]) - rho[i]) / rhoPeak;
        e.rhoMax = std::max(e.rhoMax, d), e.rhoRms += d * d;
        if (gradAt) {
            double g[3];
            gradAt(&points[3 * i], g);
            const double dg =
                std::hypot(g[0] - grad[3 * i], g[1] - grad[3 * i + 1], g[2] - grad[3 * i + 2]) /
                gradPeak;
            e.gradMax = std::max(e.gradMax, dg), e.gradRms += dg * dg;
        }
    }
    e.rhoRms = std::sqrt(e.rhoRms / double(m)), e.gradRms = std::sqrt(e.gradRms / double(m));
    return e;
}

std::uintmax_t vdbBytes(const kernels::KdeBlocks& b, double h, bool half, double* writeSeconds) {
    const auto grid = cache::toDensityGrid(b, {{0, 0, 0}, h}, {});
    grid->setSaveFloatAsHalf(half);
    const auto path = std::filesystem::temp_directory_path() /
                      ("plume-accuracy-" + std::to_string(::getpid()) + ".vdb");
    const auto t0 = Clock::now();
    openvdb::io::File f(path.string());
    f.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
    f.write({grid});
    f.close();
    *writeSeconds = seconds(t0);
    const auto size = std::filesystem::file_size(path);
    std::filesystem::remove(path);
    return size;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Accuracy of the bake's knobs against float64 eq. 1-2, with their time"};
    std::string demoName = "jet";
    std::size_t particles = 100000, points = 3000, steps = 6;
    double k = 12;
    std::string backendName = "auto";
    app.add_option("--demo", demoName, "Demo whose last step is the input")->capture_default_str();
    app.add_option("--particles", particles, "Particles")->capture_default_str();
    app.add_option("--steps", steps, "Demo steps (the last one is used)")->capture_default_str();
    app.add_option("--points", points, "Random sample points in the active region")
        ->capture_default_str();
    app.add_option("--k", k, "Kernel width factor")->capture_default_str();
    app.add_option("--backend", backendName, "Backend timed for the voxel-size rows")
        ->capture_default_str();
    CLI11_PARSE(app, argc, argv);

    try {
        // The input: the demo's last step, as float offsets from its first particle.
        std::vector<float> xyz;
        demo::DemoOptions o;
        o.particles = particles, o.steps = steps;
        const demo::SeedRegion seed = demo::generate(
            demoName, o, [&](const demo::Frame& f) { xyz.assign(f.xyz.begin(), f.xyz.end()); });
        const double r = kernels::kernelRadius(seed.volume, xyz.size() / 3, k);
        std::vector<double> pd(xyz.begin(), xyz.end());

        // Sample points: random particles moved by up to r in a random direction (inside the
        // active region, denser where the cloud is denser, as a view of it would be).
        std::mt19937_64 rng(7);
        std::uniform_int_distribution<std::size_t> pick(0, xyz.size() / 3 - 1);
        std::normal_distribution<double> gauss(0, 1);
        std::uniform_real_distribution<double> unit(0, 1);
        std::vector<double> pts;
        for (std::size_t i = 0; i < points; ++i) {
            const std::size_t p = pick(rng);
            double d[3] = {gauss(rng), gauss(rng), gauss(rng)};
            const double len = std::hypot(d[0], d[1], d[2]), s = r * std::cbrt(unit(rng)) / len;
            for (int c = 0; c < 3; ++c) pts.push_back(pd[3 * p + std::size_t(c)] + s * d[c]);
        }
        const auto t0 = Clock::now();
        std::vector<double> rho(points), grad(3 * points);
        kernels::densityAtPoints(pd, r, pts, rho, grad);
        std::printf(
            "input: %s demo, last of %zu steps, %zu particles, k = %g, r = %.5g; %zu points, "
            "float64 eq. 1-2 by brute force in %.1f s\n",
            demoName.c_str(), steps, xyz.size() / 3, k, r, points, seconds(t0));
        std::printf(
            "errors relative to the maximum of the exact value over the points; max and rms\n\n");

        const kernels::Backend backend = kernels::parseBackend(backendName);
        kernels::bake(backend, xyz,
                      {r, r / 4, true});  // warm-up: thread pool, kernel builds, pages
        std::printf("%-6s %9s %9s %10s %10s | %9s %9s | %9s %9s | %9s %9s | %8s %8s\n", "voxel",
                    "bake s", "+grad s", "active", "MiB f32", "rho max", "rho rms", "grad max",
                    "grad rms", "cdiff max", "cdiff rms", "half max", "half MiB");
        for (double n : {2.0, 3.0, 4.0, 6.0, 8.0}) {
            const double h = r / n;
            auto best = [&](bool g) {
                double t = 1e30;
                kernels::BakeOutcome out;
                for (int rep = 0; rep < 2; ++rep) {
                    const auto ts = Clock::now();
                    out = kernels::bake(backend, xyz, {r, h, g});
                    t = std::min(t, seconds(ts));
                }
                return std::make_pair(t, std::move(out));
            };
            const auto [tRho, plain] = best(false);
            const auto [tGrad, withGrad] = best(true);
            const Sampler s(withGrad.blocks, h);
            const Errors analytic = compare(
                pts, rho, grad, [&](const double* p) { return s.sample(p, 0); },
                [&](const double* p, double* g) {
                    for (int c = 0; c < 3; ++c) g[c] = s.sample(p, c + 1);
                });
            // The renderer's fallback without a baked gradient: central differences of the
            // trilinear density, one voxel apart.
            const Errors cdiff = compare(
                pts, rho, grad, [&](const double* p) { return s.sample(p, 0); },
                [&](const double* p, double* g) {
                    for (int c = 0; c < 3; ++c) {
                        double a[3] = {p[0], p[1], p[2]}, b[3] = {p[0], p[1], p[2]};
                        a[c] += h, b[c] -= h;
                        g[c] = (s.sample(a, 0) - s.sample(b, 0)) / (2 * h);
                    }
                });
            // Half storage: every stored density rounded to IEEE binary16, as OpenVDB's
            // saveFloatAsHalf writes it.
            kernels::KdeBlocks halfBlocks = plain.blocks;
            for (float& v : halfBlocks.density) v = glm::unpackHalf1x16(glm::packHalf1x16(v));
            const Sampler sh(halfBlocks, h);
            const Errors halfErr =
                compare(pts, rho, grad, [&](const double* p) { return sh.sample(p, 0); }, {});
            double wf = 0, wh = 0;
            const double mibFloat = plume::toMiB(double(vdbBytes(plain.blocks, h, false, &wf)));
            const double mibHalf = plume::toMiB(double(vdbBytes(plain.blocks, h, true, &wh)));
            char label[16];
            std::snprintf(label, sizeof label, "r/%g", n);
            std::printf(
                "%-6s %9.3f %9.3f %10zu %10.2f | %9.2e %9.2e | %9.2e %9.2e | %9.2e %9.2e | %8.2e "
                "%8.2f\n",
                label, tRho, tGrad, plain.blocks.activeVoxels, mibFloat, analytic.rhoMax,
                analytic.rhoRms, analytic.gradMax, analytic.gradRms, cdiff.gradMax, cdiff.gradRms,
                halfErr.rhoMax, mibHalf);
            std::fflush(stdout);
        }
        std::printf("\nbackend: %s\n",
                    kernels::bake(backend, std::span<const float>(xyz).first(3), {r, r / 4, false})
                        .device.c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "plume_accuracy_bake: %s\n", e.what());
        return 1;
    }
    return 0;
}
