// SPDX-License-Identifier: MIT
// Bake throughput (issue 4): our KDE bake of one 1M-particle step at k = 12 against the
// first paper's k-d tree gather (nanoflann) and OpenVDB 10's own point rasterizers, at voxel
// sizes r/4 and r/8, in one run on the same particles. Also: the machine's fp32 FMA peak and
// our fraction of it, the error of our backends against the float64 reference on sampled
// blocks, peak RSS per row, and how our backends scale with N and with k.
#include <sys/resource.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "BakePeers.h"
#include "BenchProcess.h"
#include "plume/Error.h"
#include "plume/demo/Demo.h"
#include "plume/ingest/Dataset.h"
#include "plume/kernels/Kde.h"
#if PLUME_BENCH_HAS_OPENCL
#include "plume/kernels/KdeOpenCl.h"
#endif

namespace {

using plume::kernels::KdeBlocks;
using plume::kernels::KdeSettings;
namespace bench = plume::bench;

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

using bench::peakRssMiB;
using bench::resetPeakRss;

// ---- inputs ----------------------------------------------------------------------------

struct Input {
    std::string name;
    std::vector<float> xyz;  // the grid's frame
    double seedVolume = 0;
    std::string detail;
    std::size_t count() const { return xyz.size() / 3; }
};

// The last step of a demo sequence of n particles (generated once into `dir`, then reused).
Input demoInput(const std::string& name, std::size_t n, std::size_t steps,
                const std::filesystem::path& dir) {
    const auto folder =
        dir / (name + "-" + std::to_string(n) + "-" + std::to_string(steps) + "steps");
    const auto path = folder / (name + ".h5part");
    auto load = [&]() -> std::optional<Input> {
        if (!std::filesystem::exists(path)) return std::nullopt;
        try {
            const auto ds = plume::ingest::Dataset::open(path);
            if (ds.stepCount() != steps || !ds.seedVolume()) return std::nullopt;
            const auto step = ds.readStep(steps - 1);
            if (step.count() != n) return std::nullopt;
            Input in{name, step.offsets, *ds.seedVolume(), ""};
            char text[160];
            std::snprintf(text, sizeof text,
                          "demo '%s', step %zu of %zu (t = %g), seed volume %.4g", name.c_str(),
                          steps - 1, steps, step.time, in.seedVolume);
            in.detail = text;
            return in;
        } catch (const std::exception&) {
            return std::nullopt;
        }
    };
    if (auto in = load()) return *in;
    const double t0 = now();
    std::fprintf(stderr, "generating demo '%s' with %zu particles, %zu steps into %s ...\n",
                 name.c_str(), n, steps, folder.c_str());
    plume::demo::writeDemo(name, {.particles = n, .steps = steps, .seed = 1}, folder);
    std::fprintf(stderr, "  done in %.1f s\n", now() - t0);
    if (auto in = load()) return *in;
    throw plume::Error("cannot read back the generated demo " + path.string());
}

// n particles uniform in a cube of side 3 (about the jet's extent): no clustering at all.
Input uniformInput(std::size_t n) {
    Input in{"uniform", std::vector<float>(3 * n), 27.0, "uniform random in a cube of side 3"};
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<float> u(-1.5f, 1.5f);
    for (float& v : in.xyz) v = u(rng);
    return in;
}

Input makeInput(const std::string& name, std::size_t n, std::size_t steps,
                const std::filesystem::path& dir) {
    return name == "uniform" ? uniformInput(n) : demoInput(name, n, steps, dir);
}

// ---- our backends ------------------------------------------------------------------------

struct Backend {
    std::string name;
    std::function<KdeBlocks(std::span<const float>, const KdeSettings&)> bake;
};

std::vector<Backend> ourBackends(const std::vector<std::string>& wanted) {
    auto want = [&](const char* b) {
        return std::find(wanted.begin(), wanted.end(), b) != wanted.end();
    };
    std::vector<Backend> out;
    if (want("tbb"))
        out.push_back({"TBB", [](std::span<const float> p, const KdeSettings& s) {
                           return plume::kernels::bakeBinned(p, s);
                       }});
    if (want("opencl")) {
#if PLUME_BENCH_HAS_OPENCL
        const plume::kernels::OpenClStatus cl = plume::kernels::openClStatus();
        if (cl.available) {
            std::printf("OpenCL device: %s (%s)\n", cl.device.c_str(), cl.platform.c_str());
            out.push_back({"OpenCL", [](std::span<const float> p, const KdeSettings& s) {
                               return plume::kernels::bakeOpenCl(p, s);
                           }});
        } else {
            std::printf("note: no OpenCL row: %s\n", cl.reason.c_str());
        }
#else
        std::printf(
            "note: OpenCL row not built (configure found no "
            "kernels/include/plume/kernels/KdeOpenCl.h)\n");
#endif
    }
    return out;
}

// ---- timing ------------------------------------------------------------------------------

// CPU seconds of the whole process (all threads) so far: on a shared machine a row's CPU time
// is less disturbed by other processes than its wall time.
double cpuSeconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Timed {
    double seconds = 0;  // min over runs
    double cpu = 0;      // CPU seconds of the fastest run (around all of f)
    int runs = 0;
};

// Min of `repeats` runs of f (which returns its own time); a first run longer than
// `singleLimit` seconds is not repeated (the slow peers at r/8).
Timed timeMin(const std::function<double()>& f, int repeats, double singleLimit) {
    Timed t{1e300, 0, 0};
    do {
        const double c0 = cpuSeconds(), wall = f(), cpu = cpuSeconds() - c0;
        if (wall < t.seconds) t.seconds = wall, t.cpu = cpu;
        ++t.runs;
    } while (t.runs < repeats && t.seconds <= singleLimit);
    return t;
}

// ---- accuracy against the float64 reference -----------------------------------------------

struct Accuracy {
    double rho = 0;   // max |d rho| / max rho over the checked voxels
    double grad = 0;  // max |d grad_c| / max |grad_c|, or -1 without gradient
    std::size_t blocks = 0;
};

using Origin = std::array<std::int32_t, 3>;

// Which blocks to check: the one holding the max density of `grid`, then random others.
std::vector<Origin> sampleBlocks(const KdeBlocks& grid, std::size_t count) {
    std::vector<std::size_t> picks;
    if (!grid.blockCount()) return {};
    const auto top = std::max_element(grid.density.begin(), grid.density.end());
    picks.push_back(std::size_t(top - grid.density.begin()) / KdeBlocks::kVoxels);
    std::mt19937_64 rng(42);
    std::uniform_int_distribution<std::size_t> pick(0, grid.blockCount() - 1);
    while (picks.size() < std::min(count, grid.blockCount())) {
        const std::size_t b = pick(rng);
        if (std::find(picks.begin(), picks.end(), b) == picks.end()) picks.push_back(b);
    }
    std::vector<Origin> origins;
    for (std::size_t b : picks) origins.push_back(grid.origins[b]);
    return origins;
}

// Eq. 1-2 in float64 (densityAtPoints) at every voxel of the sampled blocks, over the
// particles within reach of each block, against `got` (a block `got` lacks is skipped).
Accuracy checkAccuracy(const std::vector<float>& xyz, const KdeSettings& s, const KdeBlocks& got,
                       const std::vector<Origin>& origins) {
    constexpr std::size_t V = KdeBlocks::kVoxels;
    std::vector<std::size_t> picks;
    for (const Origin& o : origins) {
        const auto it = std::find(got.origins.begin(), got.origins.end(), o);
        if (it != got.origins.end()) picks.push_back(std::size_t(it - got.origins.begin()));
    }
    struct One {
        double dRho = 0, maxRho = 0, dGrad = 0, maxGrad = 0;
    };
    std::vector<One> res(picks.size());
    tbb::parallel_for(std::size_t(0), picks.size(), [&](std::size_t k) {
        const std::size_t b = picks[k];
        const auto& o = got.origins[b];
        double lo[3], hi[3];
        for (int c = 0; c < 3; ++c)
            lo[c] = o[std::size_t(c)] * s.voxelSize - s.radius,
            hi[c] = (o[std::size_t(c)] + 7) * s.voxelSize + s.radius;
        std::vector<double> near;
        for (std::size_t i = 0; i + 2 < xyz.size(); i += 3)
            if (xyz[i] >= lo[0] && xyz[i] <= hi[0] && xyz[i + 1] >= lo[1] && xyz[i + 1] <= hi[1] &&
                xyz[i + 2] >= lo[2] && xyz[i + 2] <= hi[2])
                near.insert(near.end(), {double(xyz[i]), double(xyz[i + 1]), double(xyz[i + 2])});
        std::vector<double> points(3 * V), rho(V), grad(s.gradient ? 3 * V : 0);
        for (std::size_t v = 0; v < V; ++v) {
            points[3 * v] = (o[0] + int(v >> 6)) * s.voxelSize;
            points[3 * v + 1] = (o[1] + int((v >> 3) & 7)) * s.voxelSize;
            points[3 * v + 2] = (o[2] + int(v & 7)) * s.voxelSize;
        }
        plume::kernels::densityAtPoints(near, s.radius, points, rho, grad);
        One& r = res[k];
        for (std::size_t v = 0; v < V; ++v) {
            r.dRho = std::max(r.dRho, std::abs(double(got.density[b * V + v]) - rho[v]));
            r.maxRho = std::max(r.maxRho, rho[v]);
            for (std::size_t c = 0; c < grad.size() / V; ++c) {
                const double g = grad[3 * v + c];
                r.dGrad =
                    std::max(r.dGrad, std::abs(double(got.gradient[3 * (b * V + v) + c]) - g));
                r.maxGrad = std::max(r.maxGrad, std::abs(g));
            }
        }
    });
    One all;
    for (const One& r : res)
        all.dRho = std::max(all.dRho, r.dRho), all.maxRho = std::max(all.maxRho, r.maxRho),
        all.dGrad = std::max(all.dGrad, r.dGrad), all.maxGrad = std::max(all.maxGrad, r.maxGrad);
    Accuracy a;
    a.blocks = picks.size();
    a.rho = all.maxRho > 0 ? all.dRho / all.maxRho : 0;
    a.grad = s.gradient ? (all.maxGrad > 0 ? all.dGrad / all.maxGrad : 0) : -1;
    return a;
}

// ---- the table ---------------------------------------------------------------------------

struct Row {
    std::string input, voxel, what;
    double build = -1;  // tree / point grid build, or -1 (included in bake)
    double buildCpu = 0;
    double bake = 0, bakeCpu = 0;
    int runs = 0;
    double speedup = -1;  // our best (same quantity) vs this row, or -1
    std::size_t active = 0;
    double rssMiB = 0;
    double load = 0;  // 1-minute load average when the row was done
    std::optional<Accuracy> accuracy;
    double total() const { return bake + std::max(0.0, build); }
    double totalCpu() const { return bakeCpu + buildCpu; }
};

void printHeader() {
    std::printf("%-8s %-4s %-30s %8s %8s %8s %3s %9s %8s %8s %10s %7s %9s %9s %5s\n", "input", "h",
                "row", "build s", "bake s", "total s", "n", "Mpart/s", "speedup", "cpu s",
                "active vox", "RSS MiB", "err rho", "err grad", "load");
}

void printRow(const Row& r, std::size_t particles) {
    char build[16] = "-", speed[16] = "-", eRho[16] = "-", eGrad[16] = "-";
    if (r.build >= 0) std::snprintf(build, sizeof build, "%.3f", r.build);
    if (r.speedup > 0) std::snprintf(speed, sizeof speed, "%.1fx", r.speedup);
    if (r.accuracy) {
        std::snprintf(eRho, sizeof eRho, "%.1e", r.accuracy->rho);
        if (r.accuracy->grad >= 0) std::snprintf(eGrad, sizeof eGrad, "%.1e", r.accuracy->grad);
    }
    std::printf("%-8s %-4s %-30s %8s %8.3f %8.3f %3d %9.2f %8s %8.3f %10zu %7.0f %9s %9s %5.1f\n",
                r.input.c_str(), r.voxel.c_str(), r.what.c_str(), build, r.bake, r.total(), r.runs,
                double(particles) / r.total() / 1e6, speed, r.totalCpu(), r.active, r.rssMiB, eRho,
                eGrad, bench::loadAverage1());
    std::fflush(stdout);
}

// Flops per (particle, voxel) pair inside the ball, an FMA counted as 2. Direct: eq. 1 as
// written, d = v - p (3), |d|^2 (5), q = 1 - |d|^2 / r^2 (2), q^3 (2), rho += (1) = 13; eq. 2
// adds q^2 d (3) and its sums (3) = 19. Minimal: with 1 - (ex^2 + ey^2) / r^2 shared by a z
// row of voxels (as our kernel does), ez (1), q (FMA 2), q^2 (1), rho += q^2 q (FMA 2) = 6;
// eq. 2 adds three FMAs = 12. Expected pairs: N * 4/3 pi (r/h)^3.
constexpr double kFlopsDensity = 13, kFlopsGradient = 19;
constexpr double kMinFlopsDensity = 6, kMinFlopsGradient = 12;
double expectedPairs(std::size_t n, double divisor) {
    return double(n) * 4.0 / 3.0 * std::numbers::pi * divisor * divisor * divisor;
}

struct Options {
    std::size_t particles = 1000000;
    int repeats = 3;
    double k = 12;
    bool quick = false, skipPeers = false, skipScaling = false;
    std::vector<std::string> backends = {"tbb", "opencl"};
    std::vector<std::string> peers = {"kdtree", "frustum", "sdf"};
    std::vector<std::string> inputs = {"jet", "uniform"};
    std::vector<double> divisors = {4, 8};
    std::size_t steps = 3;
    std::size_t checkBlocks = 24;
    std::size_t kdLeaf = 10;  // nanoflann's default; 32 and 64 were slower here
    double singleRunLimit = 10;
    std::string dir = (std::filesystem::temp_directory_path() / "plume-bench-bake").string();
};

struct FlopRate {
    std::string label;
    double divisor, pairs, seconds;
    bool gradient;
};

struct Goal {
    std::string text;
    double value, cpuValue, target;  // speedup on wall time (the goal's) and on CPU time
};

// One input at both voxel sizes: ours, then the peers. Returns the goals it checked.
std::vector<Goal> benchInput(const Input& in, const Options& opt, const std::vector<Backend>& ours,
                             std::vector<FlopRate>& flopRates, std::vector<std::string>& failures) {
    std::vector<Goal> goals;
    const std::size_t n = in.count();
    const double r = plume::kernels::kernelRadius(in.seedVolume, n, opt.k);
    std::printf("\ninput %s: %zu particles, %s, k = %g -> r = %.5g (load average %s)\n",
                in.name.c_str(), n, in.detail.c_str(), opt.k, r, bench::loadAverage().c_str());
    printHeader();
    auto want = [&](const char* p) {
        return std::find(opt.peers.begin(), opt.peers.end(), p) != opt.peers.end();
    };
    for (double div : opt.divisors) {
        const std::string hName = "r/" + std::to_string(int(div));
        const double h = r / div;
        double bestDensity = 1e300, bestGradient = 1e300, bestDensityCpu = 1e300,
               bestGradientCpu = 1e300;
        KdeBlocks activeSet;  // our density grid: the voxels the k-d tree gather visits
        std::vector<Origin> picks;
        for (const Backend& b : ours)
            for (bool gradient : {false, true}) {
                const KdeSettings s{r, h, gradient};
                KdeBlocks grid;
                resetPeakRss();
                // One untimed run first: the OpenCL program build (per settings) and first
                // touches of the TBB arena and the allocator are not what a bake costs.
                grid = b.bake(in.xyz, s);
                const Timed t = timeMin(
                    [&] {
                        grid = {};
                        const double t0 = now();
                        grid = b.bake(in.xyz, s);
                        return now() - t0;
                    },
                    opt.repeats, opt.singleRunLimit);
                Row row{in.name, hName,
                        "ours " + b.name + (gradient ? " density+grad" : " density")};
                row.bake = t.seconds, row.bakeCpu = t.cpu, row.runs = t.runs,
                row.active = grid.activeVoxels;
                row.rssMiB = peakRssMiB();
                if (picks.empty()) picks = sampleBlocks(grid, opt.checkBlocks);
                row.accuracy = checkAccuracy(in.xyz, s, grid, picks);
                printRow(row, n);
                // The test suite's tolerances: a fast wrong bake is no result.
                if (row.accuracy->rho > 1e-5 || row.accuracy->grad > 1e-4)
                    failures.push_back(in.name + " " + hName + " " + row.what);
                (gradient ? bestGradient : bestDensity) =
                    std::min(gradient ? bestGradient : bestDensity, t.seconds);
                (gradient ? bestGradientCpu : bestDensityCpu) =
                    std::min(gradient ? bestGradientCpu : bestDensityCpu, t.cpu);
                if (!gradient && !activeSet.blockCount()) activeSet = std::move(grid);
                const double pairs = expectedPairs(n, div);
                char label[120];
                std::snprintf(label, sizeof label, "%-8s %-4s %-30s", in.name.c_str(),
                              hName.c_str(), row.what.c_str());
                flopRates.push_back({label, div, pairs, t.seconds, gradient});
            }
        if (opt.skipPeers) continue;
        const bool haveOurs = !ours.empty();
        auto speedup = [&](double peer, bool gradient) {
            const double best = gradient ? bestGradient : bestDensity;
            return haveOurs ? peer / best : -1.0;
        };
        auto cpuSpeedup = [&](const Row& row, bool gradient) {
            return row.totalCpu() / (gradient ? bestGradientCpu : bestDensityCpu);
        };
#if PLUME_BENCH_HAS_NANOFLANN
        if (want("kdtree") && activeSet.blockCount()) {
            resetPeakRss();
            const double c0 = cpuSeconds();
            const bench::KdTreeGather tree(in.xyz, opt.kdLeaf);
            const double treeCpu = cpuSeconds() - c0;
            for (bool gradient : {false, true}) {
                const KdeSettings s{r, h, gradient};
                KdeBlocks grid;
                const Timed t = timeMin([&] { return tree.gather(activeSet, s, grid); },
                                        opt.repeats, opt.singleRunLimit);
                Row row{in.name, hName,
                        std::string("kd-tree gather ") + (gradient ? "density+grad" : "density")};
                row.build = tree.buildSeconds(), row.buildCpu = treeCpu;
                row.bake = t.seconds, row.bakeCpu = t.cpu, row.runs = t.runs;
                row.active = grid.activeVoxels, row.rssMiB = peakRssMiB();
                row.speedup = speedup(row.total(), gradient);
                row.accuracy = checkAccuracy(in.xyz, s, grid, picks);
                printRow(row, n);
                if (gradient && row.speedup > 0)
                    goals.push_back(
                        {in.name + " " + hName + ": ours vs k-d tree gather (density+grad)",
                         row.speedup, cpuSpeedup(row, true), 25});
            }
        }
#else
        if (want("kdtree")) std::printf("note: k-d tree peer not built (nanoflann not found)\n");
#endif
        if (want("frustum") || want("sdf")) {
            resetPeakRss();
            double build = 1e300, buildCpu = 0;
            std::unique_ptr<bench::VdbPoints> points;
            for (int k = 0; k < std::max(1, opt.repeats); ++k) {
                points.reset();
                const double c0 = cpuSeconds();
                points = std::make_unique<bench::VdbPoints>(in.xyz.data(), n, h);
                const double cpu = cpuSeconds() - c0;
                if (points->buildSeconds() < build) build = points->buildSeconds(), buildCpu = cpu;
            }
            auto vdbRow = [&](const std::string& what, const std::function<bench::PeerRun()>& run) {
                bench::PeerRun last;
                const Timed t = timeMin([&] { return (last = run()).seconds; }, opt.repeats,
                                        opt.singleRunLimit);
                Row row{in.name, hName, what};
                row.build = build, row.buildCpu = buildCpu;
                row.bake = t.seconds, row.bakeCpu = t.cpu, row.runs = t.runs;
                row.active = last.activeVoxels, row.rssMiB = peakRssMiB();
                row.speedup = speedup(row.total(), false);
                printRow(row, n);
                return row;
            };
            if (want("frustum")) {
                const Row row =
                    vdbRow("OpenVDB FrustumRasterizer", [&] { return points->frustumDensity(r); });
                if (row.speedup > 0)
                    goals.push_back(
                        {in.name + " " + hName + ": ours vs OpenVDB FrustumRasterizer (density)",
                         row.speedup, cpuSpeedup(row, false), 15});
            }
            if (want("sdf"))
                vdbRow("OpenVDB rasterizeSpheres SDF", [&] { return points->sphereSdf(r); });
        }
    }
    return goals;
}

// Our backends at h = r/4 over N (the same input kind regenerated at each N) and over k.
void benchScaling(const Options& opt, const std::vector<Backend>& ours,
                  const std::string& inputName, const std::vector<std::size_t>& counts,
                  const std::vector<double>& ks) {
    std::printf(
        "\nscaling of our backends, input %s, h = r/4 (pairs per particle constant: "
        "4/3 pi 4^3 = %.0f), min of %d\n",
        inputName.c_str(), expectedPairs(1, 4), opt.repeats);
    std::printf("%-9s %5s %9s %9s %-24s %9s %9s %9s\n", "N", "k", "r", "blocks", "backend",
                "bake s", "Mpart/s", "ns/pair");
    auto one = [&](const Input& in, double k) {
        const double r = plume::kernels::kernelRadius(in.seedVolume, in.count(), k);
        for (const Backend& b : ours)
            for (bool gradient : {false, true}) {
                const KdeSettings s{r, r / 4, gradient};
                std::size_t blocks = b.bake(in.xyz, s).blockCount();  // untimed warm-up
                const Timed t = timeMin(
                    [&] {
                        const double t0 = now();
                        blocks = b.bake(in.xyz, s).blockCount();
                        return now() - t0;
                    },
                    opt.repeats, opt.singleRunLimit);
                std::printf("%-9zu %5g %9.4g %9zu %-24s %9.3f %9.2f %9.2f\n", in.count(), k, r,
                            blocks, (b.name + (gradient ? " density+grad" : " density")).c_str(),
                            t.seconds, double(in.count()) / t.seconds / 1e6,
                            t.seconds / expectedPairs(in.count(), 4) * 1e9);
                std::fflush(stdout);
            }
    };
    for (std::size_t n : counts) one(makeInput(inputName, n, opt.steps, opt.dir), opt.k);
    const Input base = makeInput(inputName, opt.particles, opt.steps, opt.dir);
    for (double k : ks) one(base, k);
}

std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

int run(const Options& opt) {
    std::printf(
        "plume_bench_bake: %zu particles, k = %g, min of %d runs (a first run over %g s "
        "is not repeated), %u hardware threads\n",
        opt.particles, opt.k, opt.repeats, opt.singleRunLimit, std::thread::hardware_concurrency());
    std::printf("load average at start: %s\n", bench::loadAverage().c_str());
    // The peak is measured at the start and again after the peers; the larger counts (another
    // process on the cores lowers it, nothing raises it).
    auto peaks = bench::measureFmaPeaks(opt.quick ? 0.2 : 1.0);
    for (const auto& p : peaks)
        std::printf("fp32 peak, %-12s all threads: %8.1f GFLOP/s\n", p.isa.c_str(), p.gflops);
    const std::vector<Backend> ours = ourBackends(opt.backends);

    std::vector<Goal> goals;
    std::vector<FlopRate> flopRates;
    std::vector<std::string> failures;
    for (const std::string& name : opt.inputs) {
        const Input in = makeInput(name, opt.particles, opt.steps, opt.dir);
        const auto g = benchInput(in, opt, ours, flopRates, failures);
        goals.insert(goals.end(), g.begin(), g.end());
    }

    std::printf(
        "\nnotes on the rows\n"
        "  ours: from float xyz to 8^3 blocks (binning included), one untimed warm-up run "
        "(OpenCL program build) before the timed ones; err = max |d rho| / max rho "
        "and max |d grad| / max |grad| against float64 eq. 1-2 (densityAtPoints) at all voxels "
        "of %zu sampled blocks (the max-density block + random ones) of the full input\n"
        "  kd-tree gather: nanoflann 1.4 tree (leaf %zu) over all particles, one radius search "
        "per voxel of our active set (voxels with rho > 0, handed over for free), TBB over blocks; "
        "hits summed as found (no neighbour list); build = tree build\n"
        "  %s; build = point index + point data grid at h\n  %s\n"
        "  speedup = total of the row / our best total for the same quantity (density or "
        "density+grad; the OpenVDB rows against our density); cpu s = process CPU time of "
        "build + fastest bake (all threads)\n",
        opt.checkBlocks, opt.kdLeaf, bench::VdbPoints::frustumNote().c_str(),
        bench::VdbPoints::sdfNote().c_str());
    const auto again = bench::measureFmaPeaks(opt.quick ? 0.2 : 1.0);
    std::printf("\nfp32 peak again after the peers:");
    for (std::size_t i = 0; i < again.size(); ++i) {
        std::printf(" %s %.1f", again[i].isa.c_str(), again[i].gflops);
        peaks[i].gflops = std::max(peaks[i].gflops, again[i].gflops);
    }
    const double peak = peaks.front().gflops;
    std::printf(" GFLOP/s; peak used: %s %.1f GFLOP/s (the larger)\n", peaks.front().isa.c_str(),
                peak);
    std::printf(
        "achieved flop rate: expected in-ball pairs N * 4/3 pi (r/h)^3 over the bake time, "
        "times %g (density) or %g (density+grad) flops per pair for eq. 1-2 evaluated "
        "directly, or %g / %g with the row term shared (the least any per-pair gather "
        "does); an FMA counts 2\n",
        kFlopsDensity, kFlopsGradient, kMinFlopsDensity, kMinFlopsGradient);
    std::vector<std::string> flopLines;
    for (const FlopRate& f : flopRates) {
        const double gf = f.pairs * (f.gradient ? kFlopsGradient : kFlopsDensity) / f.seconds / 1e9;
        const double gfMin =
            f.pairs * (f.gradient ? kMinFlopsGradient : kMinFlopsDensity) / f.seconds / 1e9;
        char line[260];
        std::snprintf(line, sizeof line,
                      "%s %6.2f Gpairs/s  direct %6.1f GFLOP/s %5.1f %%  minimal %6.1f GFLOP/s "
                      "%5.1f %% of peak",
                      f.label.c_str(), f.pairs / f.seconds / 1e9, gf, 100 * gf / peak, gfMin,
                      100 * gfMin / peak);
        std::printf("%s\n", line);
        if (f.divisor == 8) flopLines.push_back(line);
        if (gf > peak)
            std::printf(
                "  warning: above the measured peak: the peak was measured while other "
                "processes held the cores\n");
    }
    if (!goals.empty()) std::printf("\ngoals\n");
    for (const Goal& g : goals)
        std::printf("  %-62s %6.1fx (cpu time: %6.1fx)  goal >= %gx: %s\n", g.text.c_str(), g.value,
                    g.cpuValue, g.target, g.value >= g.target ? "met" : "NOT met");
    for (const auto& l : flopLines) std::printf("  %s  (goal >= 30 %%)\n", l.c_str());

    if (!opt.skipScaling && !ours.empty()) {
        const std::vector<std::size_t> counts =
            opt.quick ? std::vector<std::size_t>{5000, 20000}
                      : std::vector<std::size_t>{100000, 1000000, 4000000};
        const std::vector<double> ks =
            opt.quick ? std::vector<double>{4, 12} : std::vector<double>{4, 8, 12, 16};
        for (const std::string& name : opt.inputs) benchScaling(opt, ours, name, counts, ks);
    }
    std::printf(
        "\npeak RSS of the whole run: see the rows (reset per row); process VmHWM now %.0f MiB\n",
        peakRssMiB());
    std::printf("load average at end: %s\n", bench::loadAverage().c_str());
    for (const auto& f : failures)
        std::printf(
            "ACCURACY FAILURE: %s beyond 1e-5 max rho / 1e-4 max |grad| of the float64 "
            "reference\n",
            f.c_str());
    return failures.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "Bake throughput: plume's KDE bake vs the k-d tree gather and OpenVDB's rasterizers"};
    Options opt;
    std::string backends = "tbb,opencl", peers = "kdtree,frustum,sdf", inputs = "jet,uniform",
                divisors = "4,8";
    app.add_option("--particles", opt.particles, "Particles in the step")->capture_default_str();
    app.add_option("--repeats", opt.repeats, "Timed runs per row (min reported)")
        ->capture_default_str();
    app.add_option("--k", opt.k, "Kernel width factor of the radius rule")->capture_default_str();
    app.add_flag("--quick", opt.quick, "Small sizes for a smoke test");
    app.add_flag("--skip-peers", opt.skipPeers, "Only our backends");
    app.add_flag("--skip-scaling", opt.skipScaling, "No N / k scaling tables");
    app.add_option("--backends", backends, "Our backends: tbb,opencl")->capture_default_str();
    app.add_option("--peers", peers, "Peers: kdtree,frustum,sdf")->capture_default_str();
    app.add_option("--inputs", inputs, "Inputs: jet,dambreak,karman,uniform")
        ->capture_default_str();
    app.add_option("--divisors", divisors, "Voxel sizes as r / d")->capture_default_str();
    app.add_option("--kdtree-leaf", opt.kdLeaf, "nanoflann's maximum leaf size")
        ->capture_default_str();
    app.add_option("--steps", opt.steps, "Demo steps generated (the last one is baked)")
        ->capture_default_str();
    app.add_option("--check-blocks", opt.checkBlocks, "Blocks checked against float64")
        ->capture_default_str();
    app.add_option("--single-run-limit", opt.singleRunLimit,
                   "A first run longer than this (s) is not repeated")
        ->capture_default_str();
    app.add_option("--dir", opt.dir, "Where generated demo inputs are kept")->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    opt.backends = splitList(backends), opt.peers = splitList(peers),
    opt.inputs = splitList(inputs);
    opt.divisors.clear();
    for (const std::string& d : splitList(divisors)) opt.divisors.push_back(std::stod(d));
    if (opt.quick) {
        if (app.count("--particles") == 0) opt.particles = 20000;
        if (app.count("--repeats") == 0) opt.repeats = 1;
        if (app.count("--steps") == 0) opt.steps = 2;
        if (app.count("--check-blocks") == 0) opt.checkBlocks = 4;
    }
    try {
        return run(opt);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "plume_bench_bake: %s\n", e.what());
        return 1;
    }
}
