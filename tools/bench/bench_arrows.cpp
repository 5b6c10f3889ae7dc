// SPDX-License-Identifier: MIT
// Pathline clustering for trajectory arrows: the paper's O(n^2) greedy loop vs ours (a spatial
// hash on the last positions, same references in the same order), on the Karman demo's last
// three frames at 30k, 100k and 300k particles, thresholds as `plume render` derives them from
// the kernel radius. Same clusters checked in the run. Where the brute force would run longer
// than --brute-seconds it is timed on its first references and extrapolated by its exact pair
// count (which follows from the clusters: a pathline in cluster c is tested by references 0..c).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

#include "BenchProcess.h"
#include "plume/demo/Demo.h"
#include "plume/kernels/Kde.h"
#include "plume/kernels/Pathlines.h"

using namespace plume;
using Clock = std::chrono::steady_clock;

namespace {

using bench::peakRssMiB;

double seconds(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The brute force's pair tests, from the clusters alone (see the file comment).
std::uint64_t brutePairTests(const kernels::Clusters& c) {
    std::uint64_t n = 0;
    for (std::size_t j = 0; j < c.clusterOf.size(); ++j) {
        const std::int32_t k = c.clusterOf[j];
        if (k < 0) continue;
        n += std::uint64_t(k) + (c.reference[std::size_t(k)] == j ? 0 : 1);
    }
    return n;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Pathline clustering: brute force vs spatial hash, same clusters"};
    std::vector<std::size_t> sizes{30000, 100000, 300000};
    std::size_t steps = 20;
    int repeats = 3;
    double bruteSeconds = 60, k = 12;
    std::vector<double> radii{0.5, 2.0};
    app.add_option("--sizes", sizes, "Particle counts (Karman demo)");
    app.add_option("--steps", steps, "Demo steps generated (the last three are the window)")
        ->capture_default_str();
    app.add_option("--repeats", repeats, "Timed repetitions of ours (min)")->capture_default_str();
    app.add_option("--brute-seconds", bruteSeconds,
                   "Run the brute force in full when predicted below this")
        ->capture_default_str();
    app.add_option("--k", k, "Kernel radius factor (thresholds derive from r)")
        ->capture_default_str();
    app.add_option("--cluster-radii", radii,
                   "Thresholds 3 (f r)^2 for these f (2: the scene default)");
    CLI11_PARSE(app, argc, argv);
    int failures = 0;
    std::printf(
        "pathline clustering, Karman demo, window 3, threshold 3 (f r)^2, min length r/4, min "
        "cluster 20 (f = 2: the scene defaults)\n");
    std::printf("%9s %4s %9s %8s %8s %12s %10s %12s %12s %9s %6s %s\n", "pathlines", "f",
                "clusters", "kept", "ours ms", "pair tests", "brute s", "brute tests", "brute how",
                "speed-up", "same", "load");
    for (const std::size_t n : sizes) {
        demo::DemoOptions o;
        o.particles = n, o.steps = std::max<std::size_t>(steps, 3);
        std::vector<std::vector<float>> frames;
        const demo::SeedRegion seed = demo::generate("karman", o, [&](const demo::Frame& f) {
            frames.emplace_back(f.xyz.begin(), f.xyz.end());
            if (frames.size() > 3) frames.erase(frames.begin());
        });
        const std::size_t count = frames.back().size() / 3;
        kernels::Pathlines p;
        p.window = 3;
        p.xyz.resize(count * 9);
        for (std::size_t i = 0; i < count; ++i)  // demo rows are stable ids
            for (std::size_t s = 0; s < 3; ++s)
                for (std::size_t a = 0; a < 3; ++a) p.xyz[9 * i + 3 * s + a] = frames[s][3 * i + a];
        const double r = kernels::kernelRadius(seed.volume, count, k);
        for (const double f : radii) {
            const kernels::ClusterSettings cs{3 * (f * r) * (f * r), r / 4, 20};

            kernels::Clusters ours;
            double best = 1e30;
            for (int rep = 0; rep < std::max(repeats, 1); ++rep) {
                const auto t0 = Clock::now();
                ours = kernels::clusterPathlines(p, cs);
                best = std::min(best, seconds(t0));
            }
            const std::uint64_t bruteTests = brutePairTests(ours);
            // A short prefix of the brute force gives its time per pair test.
            std::size_t refs = std::min<std::size_t>(ours.reference.size(), 50);
            auto t0 = Clock::now();
            kernels::Clusters prefix = kernels::clusterPathlinesBruteForce(p, cs, refs);
            double prefixTime = seconds(t0);
            while (prefixTime < 0.5 && refs < ours.reference.size()) {
                refs = std::min(ours.reference.size(), refs * 4);
                t0 = Clock::now();
                prefix = kernels::clusterPathlinesBruteForce(p, cs, refs);
                prefixTime = seconds(t0);
            }
            const double perTest =
                prefixTime / double(std::max<std::uint64_t>(prefix.pairTests, 1));
            const double predicted = perTest * double(bruteTests);
            bool same = true;
            double bruteTime = predicted;
            std::string how = "extrapolated";
            if (refs >= ours.reference.size() || predicted <= bruteSeconds) {
                t0 = Clock::now();
                const kernels::Clusters full = refs >= ours.reference.size()
                                                   ? prefix
                                                   : kernels::clusterPathlinesBruteForce(p, cs);
                bruteTime = refs >= ours.reference.size() ? prefixTime : seconds(t0);
                same = full.clusterOf == ours.clusterOf && full.reference == ours.reference &&
                       full.kept == ours.kept && full.pairTests == bruteTests;
                how = "full run";
            } else {  // the prefix's clusters are complete: they must be ours
                for (std::size_t j = 0; j < count; ++j) {
                    const std::int32_t a = prefix.clusterOf[j], b = ours.clusterOf[j];
                    if (a == -1 || b == -1 || b < std::int32_t(refs))
                        same = same && a == b;  // length filter, or formed
                    else
                        same = same && a == -2;  // not reached yet
                }
                same = same && std::equal(prefix.reference.begin(), prefix.reference.end(),
                                          ours.reference.begin());
                how = "first " + std::to_string(refs) + " refs";
            }
            failures += !same;
            std::printf("%9zu %4.1f %9zu %8zu %8.2f %12llu %10.2f %12llu %12s %8.0fx %6s %s\n",
                        count, f, ours.reference.size(), ours.kept.size(), 1e3 * best,
                        static_cast<unsigned long long>(ours.pairTests), bruteTime,
                        static_cast<unsigned long long>(bruteTests), how.c_str(), bruteTime / best,
                        same ? "yes" : "NO", bench::loadAverage().c_str());
            std::fflush(stdout);
        }
    }
    std::printf("peak RSS %.0f MiB\n", peakRssMiB());
    return failures ? 1 : 0;
}
