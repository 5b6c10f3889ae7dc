// SPDX-License-Identifier: MIT
// The OpenCL bake against the float64 reference, block for block (|drho| <= 1e-5 max rho,
// |dgrad| <= 1e-4 max |grad|), and its program cache. PoCL is a project dependency: without an
// OpenCL device these tests fail, unless PLUME_ALLOW_NO_OPENCL=1 turns them into skips.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "KdeCompare.h"
#include "KdeOpenClDetail.h"
#include "ProgramCache.h"
#include "plume/Error.h"
#include "plume/kernels/Kde.h"
#include "plume/kernels/KdeOpenCl.h"

using namespace plume::kernels;
using plume::kernels::test::expectMatchesGolden;
using plume::kernels::test::expectSameGrid;
using plume::kernels::test::gradientAt;
using plume::kernels::test::toDouble;

namespace {

// The program cache under the build folder unless the caller chose one (before any bake).
[[maybe_unused]] const bool kCacheFolderSet = [] {
#ifdef PLUME_TEST_CL_CACHE
    ::setenv("PLUME_CL_CACHE", PLUME_TEST_CL_CACHE, 0);
#endif
    return true;
}();

bool allowNoOpenCl() {
    const char* v = std::getenv("PLUME_ALLOW_NO_OPENCL");
    return v && std::string(v) == "1";
}

#define PLUME_REQUIRE_OPENCL()                                                                  \
    do {                                                                                        \
        const OpenClStatus st = openClStatus();                                                 \
        if (!st.available) {                                                                    \
            if (allowNoOpenCl()) GTEST_SKIP() << "no OpenCL device: " << st.reason;             \
            FAIL() << "no OpenCL device: " << st.reason                                         \
                   << " (PoCL is a project dependency; PLUME_ALLOW_NO_OPENCL=1 skips instead)"; \
        }                                                                                       \
    } while (0)

std::vector<float> normalCloud(std::size_t n, float sigma, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> d(0.0f, sigma);
    std::vector<float> xyz(3 * n);
    for (float& v : xyz) v = d(rng);
    return xyz;
}

std::vector<float> uniformCloud(std::size_t n, float lo, float hi, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(lo, hi);
    std::vector<float> xyz(3 * n);
    for (float& v : xyz) v = d(rng);
    return xyz;
}

// Prints the worst differences (the figures quoted in the docs), then returns them.
test::GridDifference expectSame(const KdeBlocks& got, const KdeBlocks& ref, bool gradient,
                                const char* what) {
    const auto d = expectSameGrid(got, ref, gradient, what);
    std::printf("    %-40s max |drho| = %.2e max rho, max |dgrad| = %.2e max |grad|\n", what, d.rho,
                d.grad);
    return d;
}

void expectMatchesReference(const std::vector<float>& xyz, const KdeSettings& s, const char* what) {
    const KdeBlocks got = bakeOpenCl(xyz, s);
    const KdeBlocks ref = bakeReference(toDouble(xyz), s);
    expectSame(got, ref, s.gradient, what);
    EXPECT_EQ(got.gradient.size(), s.gradient ? 3 * got.density.size() : 0u) << what;
}

// Gradient at voxel (i, j, k), 0 when the voxel is in no block.

}  // namespace

TEST(KdeOpenCl, FindsADevice) {
    PLUME_REQUIRE_OPENCL();
    const OpenClStatus st = openClStatus();
    EXPECT_FALSE(st.device.empty());
    EXPECT_FALSE(st.platform.empty());
    EXPECT_TRUE(st.reason.empty()) << st.reason;
}

TEST(KdeOpenCl, MatchesTheReferenceOnRandomClouds) {
    PLUME_REQUIRE_OPENCL();
    const auto xyz = normalCloud(3000, 0.3f, 7);
    for (double f : {0.25, 0.125}) {
        expectMatchesReference(xyz, {0.2, 0.2 * f, true},
                               f > 0.2 ? "normal cloud, h = r/4" : "normal cloud, h = r/8");
        expectMatchesReference(xyz, {0.2, 0.2 * f, false}, "normal cloud, no gradient");
    }
    // Denser and negative: most voxels gather from several neighbouring leaves.
    expectMatchesReference(uniformCloud(4000, -0.7f, 0.3f, 11), {0.15, 0.15 / 6, true},
                           "uniform cloud, h = r/6");
}

TEST(KdeOpenCl, MatchesTheReferenceOnALatticeOneParticleAndTwoParticlesRApart) {
    PLUME_REQUIRE_OPENCL();
    std::vector<float> lattice;
    for (int x = 0; x < 12; ++x)
        for (int y = 0; y < 12; ++y)
            for (int z = 0; z < 12; ++z)
                lattice.insert(lattice.end(), {x * 0.1f, y * 0.1f, z * 0.1f});
    const KdeSettings s{0.3, 0.05, true};
    expectMatchesReference(lattice, s, "lattice");
    expectMatchesReference(std::vector<float>{0.4f, -0.7f, 1.3f}, s, "one particle");

    // Exactly r apart on a voxel row: each particle's voxel sees only itself (the kernel is 0
    // at distance r), the midpoint sees both at half the radius.
    const std::vector<float> two = {0.0f, 0.0f, 0.0f, 0.5f, 0.0f, 0.0f};
    const KdeSettings t{0.5, 0.125, true};
    expectMatchesReference(two, t, "two particles r apart");
    const KdeBlocks b = bakeOpenCl(two, t);
    EXPECT_NEAR(b.densityAt(0, 0, 0), 1.0, 1e-6);
    EXPECT_NEAR(b.densityAt(4, 0, 0), 1.0, 1e-6);
    EXPECT_NEAR(b.densityAt(2, 0, 0), 2 * std::pow(0.75, 3), 1e-6);
    EXPECT_NEAR(gradientAt(b, 2, 0, 0)[0], 0.0, 1e-5);
}

TEST(KdeOpenCl, ParticlesOnLeafCellAndSubBlockBoundaries) {
    PLUME_REQUIRE_OPENCL();
    const float h = 0.1f;
    std::vector<float> edge;
    // Multiples of 8 h (leaf corners and faces), 4 h (sub-block faces), 2 h (cell faces), on
    // both sides of 0, and just below a leaf face (local coordinate rounds to 8).
    for (float a : {0.0f, 0.8f, -0.8f, 1.6f, -1.6f, 0.4f, -0.4f, 0.2f, 0.6f, -0.2f,
                    std::nextafter(0.8f, 0.0f)})
        for (float b : {0.0f, 0.8f, -0.4f}) edge.insert(edge.end(), {a, b, a == 0.0f ? b : -a});
    expectMatchesReference(edge, {0.35, h, true}, "leaf boundaries, r = 3.5 h");
    expectMatchesReference(edge, {0.8, h, true}, "leaf boundaries, r = 8 h");
    expectMatchesReference(edge, {0.81, h, false}, "leaf boundaries, r just over a leaf");
}

TEST(KdeOpenCl, AMillionCoincidentParticlesSumWithinTolerance) {
    PLUME_REQUIRE_OPENCL();
    const std::size_t n = 1000000;
    const std::vector<float> same(3 * n, 0.123f);
    const KdeSettings s{0.35, 0.1, true};
    // Exact answer: n times one particle's (the float64 reference of 10^6 particles is slow).
    const std::vector<double> one = {double(0.123f), double(0.123f), double(0.123f)};
    KdeBlocks ref = bakeReference(one, s);
    for (float& v : ref.density) v = float(double(v) * double(n));
    for (float& v : ref.gradient) v = float(double(v) * double(n));
    ref.maxDensity *= double(n);
    const KdeBlocks got = bakeOpenCl(same, s);
    expectSame(got, ref, true, "10^6 coincident particles");
    const double d = double(0.123f) - 0.1;
    EXPECT_NEAR(got.maxDensity, 1e6 * std::pow(1 - 3 * d * d / (0.35 * 0.35), 3), 1e-5 * 1e6);
}

TEST(KdeOpenCl, RadiusBelowOneVoxel) {
    PLUME_REQUIRE_OPENCL();
    const auto xyz = uniformCloud(3000, 0.0f, 2.0f, 3);
    const double h = 0.1;
    expectMatchesReference(xyz, {0.6 * h, h, true}, "r = 0.6 h");
    expectMatchesReference(xyz, {0.3 * h, h, false}, "r = 0.3 h");
    // Still conserves the integral on average over sub-voxel positions.
    const auto many = uniformCloud(20000, 0.0f, 10.0f, 5);
    const KdeBlocks b = bakeOpenCl(many, {0.6 * h, h, false});
    double sum = 0;
    for (float v : b.density) sum += v;
    EXPECT_NEAR(sum * h * h * h / (20000 * kernelIntegral(0.6 * h)), 1.0, 0.02);
}

TEST(KdeOpenCl, EmptyInput) {
    PLUME_REQUIRE_OPENCL();
    std::size_t skipped = 7;
    const KdeBlocks empty = bakeOpenCl({}, {0.1, 0.01, true}, &skipped);
    EXPECT_EQ(empty.blockCount(), 0u);
    EXPECT_EQ(empty.maxDensity, 0.0);
    EXPECT_EQ(empty.activeVoxels, 0u);
    EXPECT_EQ(skipped, 0u);
    EXPECT_THROW(bakeOpenCl({}, {0.0, 0.01, false}), plume::Error);
    EXPECT_THROW(bakeOpenCl({}, {0.1, -1.0, false}), plume::Error);
}

TEST(KdeOpenCl, UnplaceableParticlesAreSkippedLikeBakeBinned) {
    PLUME_REQUIRE_OPENCL();
    const double h = 0.01, leaf = 8 * h, edge = double((1 << 20) - 2);
    const float inf = std::numeric_limits<float>::infinity(),
                nan = std::numeric_limits<float>::quiet_NaN();
    // Just inside and just outside +-(2^20 - 2) leaves, far beyond, and not finite.
    const std::vector<float> placed = {0.0f, 0.0f, 0.0f, float((edge - 1.5) * leaf),
                                       0.0f, 0.0f, 0.0f, float(-(edge - 1.5) * leaf),
                                       0.0f};
    std::vector<float> all = placed;
    for (float v :
         {float((edge + 0.5) * leaf), float(-(edge + 0.5) * leaf), 3e30f, -3e30f, inf, -inf, nan})
        all.insert(all.end(), {0.5f, v, 0.5f});
    all.insert(all.end(), {nan, nan, nan});
    std::size_t skipped = 0, binnedSkipped = 0;
    const KdeSettings s{0.1, h, true};
    const KdeBlocks got = bakeOpenCl(all, s, &skipped);
    bakeBinned(all, s, &binnedSkipped);
    EXPECT_EQ(skipped, binnedSkipped);
    EXPECT_EQ(skipped, 8u);
    expectSame(got, bakeReference(toDouble(placed), s), true, "the placeable particles");
}

TEST(KdeOpenCl, MatchesTheGoldenValuesAsGivenAndShiftedBy1e6) {
    PLUME_REQUIRE_OPENCL();
    expectMatchesGolden(
        [](std::span<const float> xyz, const KdeSettings& s) { return bakeOpenCl(xyz, s); });
}

TEST(KdeOpenCl, IsDeterministicAndAgreesWithBakeBinnedAtScale) {
    PLUME_REQUIRE_OPENCL();
    const auto xyz = uniformCloud(100000, 0.0f, 1.0f, 21);
    const double r = kernelRadius(1.0, 100000);
    for (double f : {0.25, 0.125}) {
        const KdeSettings s{r, r * f, true};
        const KdeBlocks a = bakeOpenCl(xyz, s), b = bakeOpenCl(xyz, s);
        EXPECT_EQ(a.origins, b.origins);
        EXPECT_EQ(a.density, b.density);
        EXPECT_EQ(a.gradient, b.gradient);
        // Same blocks in the same (ascending) order as bakeBinned, same values within tolerance.
        const KdeBlocks binned = bakeBinned(xyz, s);
        EXPECT_TRUE(std::is_sorted(a.origins.begin(), a.origins.end()));
        expectSame(a, binned, true,
                   f > 0.2 ? "100k uniform vs bakeBinned, r/4" : "100k uniform vs bakeBinned, r/8");
        for (std::size_t i = 0; i < a.blockCount(); ++i) {
            const float* d = a.density.data() + i * 512;
            ASSERT_TRUE(std::any_of(d, d + 512, [](float v) { return v > 0; })) << "block " << i;
        }
    }
}

TEST(KdeOpenCl, IsolatedParticlesInAHugeBoxSpanSeveralLaunches) {
    PLUME_REQUIRE_OPENCL();
    // 3000 particles, each alone in its leaf, 8 candidate leaves each: more candidates than one
    // launch takes, and a bounding box too large for the dense candidate marks.
    const auto xyz = uniformCloud(3000, -50.0f, 50.0f, 17);
    expectMatchesReference(xyz, {0.006, 0.01, true}, "isolated particles, several launches");
}

TEST(KdeOpenCl, ConcurrentBakesGiveTheSerialAnswer) {
    PLUME_REQUIRE_OPENCL();
    const auto xyz = uniformCloud(20000, 0.0f, 1.0f, 5);
    const KdeSettings s{0.08, 0.02, true};
    const KdeBlocks serial = bakeOpenCl(xyz, s);
    std::vector<KdeBlocks> got(4);
    std::vector<std::thread> threads;
    for (auto& g : got) threads.emplace_back([&] { g = bakeOpenCl(xyz, s); });
    for (auto& t : threads) t.join();
    for (const auto& g : got) {
        EXPECT_EQ(g.origins, serial.origins);
        EXPECT_EQ(g.density, serial.density);
        EXPECT_EQ(g.gradient, serial.gradient);
    }
}

TEST(KdeOpenCl, ProgramCacheSurvivesGarbageAndForeignEntries) {
    PLUME_REQUIRE_OPENCL();
    namespace fs = std::filesystem;
    const fs::path dir =
        fs::path(::testing::TempDir()) / ("plume-cl-cache-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const char* previous = std::getenv("PLUME_CL_CACHE");
    const std::string saved = previous ? previous : "";
    ::setenv("PLUME_CL_CACHE", dir.c_str(), 1);
    const auto one = uniformCloud(500, 0.0f, 1.0f, 9);
    const KdeSettings s{0.2, 0.05, true};
    const KdeBlocks expected = bakeReference(toDouble(one), s);
    auto rebuild = [] {
        detail::forgetOpenClProgram();
        return detail::openClProgram();
    };
    auto overwrite = [](const fs::path& p, const std::string& bytes) {
        std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
    };

    const auto built = rebuild();
    EXPECT_FALSE(built.fromCache);
    EXPECT_EQ(built.cacheProblem, "");
    ASSERT_TRUE(fs::exists(built.cacheFile)) << built.cacheFile;
    EXPECT_EQ(built.cacheFile.parent_path(), dir);
    const auto loaded = rebuild();
    EXPECT_TRUE(loaded.fromCache) << loaded.cacheProblem;
    expectSameGrid(bakeOpenCl(one, s), expected, true, "from the cached binary");

    struct Case {
        const char* what;
        std::string bytes;
    };
    const std::string good = *programcache::readFile(built.cacheFile);
    const std::vector<Case> cases = {
        {"garbage", "this is not a program binary, not even close"},
        {"empty", ""},
        {"truncated", good.substr(0, good.size() / 2)},
        {"well-formed entry, foreign payload",
         programcache::encode(built.cacheKey, std::string(5000, '\x7f'))},
        {"entry for another key", programcache::encode(built.cacheKey + "x", good)},
    };
    for (const auto& c : cases) {
        overwrite(built.cacheFile, c.bytes);
        const auto info = rebuild();
        EXPECT_FALSE(info.fromCache) << c.what;
        EXPECT_NE(info.cacheProblem, "") << c.what;
        expectSameGrid(bakeOpenCl(one, s), expected, true, c.what);
        // The bad file was replaced by a good one.
        const auto bytes = programcache::readFile(built.cacheFile);
        ASSERT_TRUE(bytes) << c.what;
        EXPECT_TRUE(programcache::decode(built.cacheKey, *bytes).has_value()) << c.what;
        EXPECT_TRUE(rebuild().fromCache) << c.what;
    }
    // No temporary files left behind.
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().extension(), ".clbin") << e.path();

    if (previous)
        ::setenv("PLUME_CL_CACHE", saved.c_str(), 1);
    else
        ::unsetenv("PLUME_CL_CACHE");
    detail::forgetOpenClProgram();
    fs::remove_all(dir);
}

TEST(KdeOpenCl, ProgramCacheEntries) {
    const std::string key = programcache::key("src", "-O", "dev", "1.0", "OpenCL 3.0");
    EXPECT_NE(programcache::fileName(key),
              programcache::fileName(programcache::key("src", "-O", "dev", "1.1", "OpenCL 3.0")));
    EXPECT_NE(key, programcache::key("src-O", "", "dev", "1.0", "OpenCL 3.0"));
    const std::string entry = programcache::encode(key, "payload");
    EXPECT_EQ(programcache::decode(key, entry).value_or(""), "payload");
    std::string problem;
    std::string flipped = entry;
    flipped.back() ^= 1;
    EXPECT_FALSE(programcache::decode(key, flipped, &problem));
    EXPECT_NE(problem, "");
    EXPECT_FALSE(programcache::decode(key, entry + "x"));
    EXPECT_FALSE(programcache::decode("other", entry));
}

// Throughput on the case; not run by default (no timed assertions in tests):
//   plume_kernels_tests --gtest_also_run_disabled_tests --gtest_filter='*Throughput*'
// PLUME_CL_PROFILE=1 adds the host/device split of every bake.
TEST(KdeOpenClBench, DISABLED_ThroughputOnAMillionUniformParticles) {
    PLUME_REQUIRE_OPENCL();
    const std::size_t n = 1000000;
    const auto xyz = uniformCloud(n, 0.0f, 1.0f, 1);
    const double r = kernelRadius(1.0, n);
    // Best wall time and best process CPU time (all threads) over `runs`: with other work on the
    // cores the CPU time is the steadier figure.
    auto cpuSeconds = [] {
        rusage u{};
        getrusage(RUSAGE_SELF, &u);
        return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
               1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
    };
    auto minTime = [&](int runs, auto&& f) {
        std::pair<double, double> best{1e30, 1e30};
        for (int i = 0; i < runs; ++i) {
            const auto t0 = std::chrono::steady_clock::now();
            const double c0 = cpuSeconds();
            f();
            best.second = std::min(best.second, cpuSeconds() - c0);
            best.first = std::min(
                best.first,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        return best;
    };
    const int runs =
        std::getenv("PLUME_BENCH_RUNS") ? std::atoi(std::getenv("PLUME_BENCH_RUNS")) : 5;
    const bool withBinned = !std::getenv("PLUME_BENCH_NO_BINNED");
    for (double f : {0.25, 0.125})
        for (bool grad : {false, true}) {
            const KdeSettings s{r, r * f, grad};
            bakeOpenCl(xyz, s);  // warm: program built, pages touched
            double load[3] = {0, 0, 0};
            getloadavg(load, 3);
            const auto [t, cpu] = minTime(runs, [&] { bakeOpenCl(xyz, s); });
            const auto [tb, cpub] =
                withBinned ? minTime(3, [&] { bakeBinned(xyz, s); }) : std::pair{0.0, 0.0};
            // Useful pairs (voxel, particle closer than r): N * (4/3) pi (r/h)^3 on average, at
            // 19 flops each with the gradient, 13 without (3 sub, 5 for d^2, 2 for q, q^2, q^3,
            // the density sum, 6 for the gradient sums).
            const double pairs = double(n) * 4.0 / 3.0 * M_PI / (f * f * f);
            const double flops = pairs * (grad ? 19.0 : 13.0);
            std::printf(
                "h = r/%g, gradient %-3s: OpenCL %.3f s wall (%.3f s CPU; %.2f Gpair/s, %.1f "
                "GFLOP/s "
                "useful), bakeBinned %.3f s (%.3f s CPU), load %.2f %.2f %.2f\n",
                1 / f, grad ? "yes" : "no", t, cpu, pairs / t * 1e-9, flops / t * 1e-9, tb, cpub,
                load[0], load[1], load[2]);
        }
}

// kernels/kde.cl compiled with warnings as errors (issue 21): what a stricter GPU compiler
// would reject should fail here first. The build log is scanned too, for a compiler that
// ignores -Werror.
TEST(OpenClKernels, KdeBuildsWithWarningsAsErrors) {
    PLUME_REQUIRE_OPENCL();
    const detail::OpenClCompileCheck c = detail::compileOpenClSource("-Werror");
    EXPECT_TRUE(c.built) << "kde.cl with '" << c.options << "' on " << c.device << ": " << c.status
                         << "\n"
                         << c.log;
    std::string lower = c.log;
    for (char& ch : lower) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    EXPECT_EQ(lower.find("warning"), std::string::npos)
        << "kde.cl build log on " << c.device << ":\n"
        << c.log;
}

// The device's compiler honours -Werror: a planted #warning builds without it and fails with it.
TEST(OpenClKernels, WarningsAsErrorsIsHonoured) {
    PLUME_REQUIRE_OPENCL();
    const char* planted =
        "#warning plume planted warning\n__kernel void planted(__global int* out) { out[0] = 1; "
        "}\n";
    const detail::OpenClCompileCheck lax = detail::compileOpenClSource("", planted);
    ASSERT_TRUE(lax.built) << lax.status << "\n" << lax.log;
    EXPECT_NE(lax.log.find("planted warning"), std::string::npos) << "no warning in the log:\n"
                                                                  << lax.log;
    const detail::OpenClCompileCheck strict = detail::compileOpenClSource("-Werror", planted);
    if (strict.built)
        GTEST_SKIP() << strict.device
                     << " ignores -Werror; KdeBuildsWithWarningsAsErrors still scans the build log";
    EXPECT_NE(strict.log.find("planted warning"), std::string::npos) << strict.log;
}
