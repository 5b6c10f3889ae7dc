// SPDX-License-Identifier: MIT
// The dam-break demo: frames and seeding, tracers that follow the water, the SPH physics
// (read back from the cache file, whose layout docs/demos/dambreak.md documents) and the cache.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "plume/Error.h"
#include "plume/demo/Demo.h"

namespace {

namespace fs = std::filesystem;
using plume::demo::DemoOptions;

// The documented set-up.
constexpr double kTank[3] = {1.6, 0.2, 1.2};
constexpr double kColumnX = 0.3, kColumnZ = 0.6;
constexpr double kSeedCentre[3] = {0.3, 0.1, 0.2};
constexpr double kSeedRadius = 0.15;
constexpr double kH = 1.3 * 0.025;
constexpr double kDuration = 2.0;
constexpr double kGravity = 9.81;
constexpr std::size_t kSphParticles = 12 * 8 * 24;
constexpr std::size_t kSphFrames = 201;

struct Sequence {
    std::vector<double> times;
    std::vector<std::vector<float>> xyz, velocity;
    plume::demo::SeedRegion region;
    double seconds = 0.0;
};

Sequence generateSequence(const DemoOptions& options) {
    Sequence out;
    const auto start = std::chrono::steady_clock::now();
    out.region = plume::demo::generate("dambreak", options, [&](const plume::demo::Frame& f) {
        out.times.push_back(f.time);
        out.xyz.emplace_back(f.xyz.begin(), f.xyz.end());
        out.velocity.emplace_back(f.velocity.begin(), f.velocity.end());
    });
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

/// Shared by every test here and across their processes (ctest runs each test on its own),
/// so a machine pays for the SPH run once.
fs::path sharedCacheDir() {
    return fs::temp_directory_path() / "plume-dambreak-test-cache";
}

DemoOptions options(const fs::path& cacheDir, std::size_t particles = 3000, std::size_t steps = 41,
                    std::uint64_t seed = 7) {
    return {
        .particles = particles, .steps = steps, .seed = seed, .cacheDir = cacheDir, .progress = {}};
}

const Sequence& sharedSequence() {
    static const Sequence shared = generateSequence(options(sharedCacheDir()));
    return shared;
}

bool same(const Sequence& a, const Sequence& b) {
    return a.times == b.times && a.xyz == b.xyz && a.velocity == b.velocity;
}

/// A folder of one test's own, removed afterwards.
struct ScratchDir {
    static std::string stamp() {
        return std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());
    }
    const fs::path path = fs::temp_directory_path() / ("plume-dambreak-test-" + stamp());
    ScratchDir() { fs::create_directories(path); }
    ~ScratchDir() {
        std::error_code ignored;
        fs::remove_all(path, ignored);
    }
};

std::vector<fs::path> filesContaining(const fs::path& dir, const std::string& text) {
    std::vector<fs::path> found;
    for (const auto& entry : fs::directory_iterator(dir))
        if (entry.path().filename().string().find(text) != std::string::npos)
            found.push_back(entry.path());
    return found;
}

/// The newest SPH cache file in `dir` (an older model version may have left one too).
fs::path cacheFile(const fs::path& dir) {
    std::vector<fs::path> files = filesContaining(dir, "dambreak-sph-");
    std::erase_if(files, [](const fs::path& p) { return p.extension() != ".bin"; });
    const auto newest = std::max_element(files.begin(), files.end(), [](auto& a, auto& b) {
        return fs::last_write_time(a) < fs::last_write_time(b);
    });
    return newest == files.end() ? fs::path() : *newest;
}

std::vector<char> readBytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const fs::path& path, const std::vector<char>& bytes, std::size_t count) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(count));
}

/// The SPH frames, parsed from the documented layout with its FNV-1a checksum.
struct SphFile {
    std::size_t particles = 0;
    std::vector<double> times;
    std::vector<float> xyz, velocity;
    const float* x(std::size_t frame) const { return xyz.data() + 3 * frame * particles; }
    const float* v(std::size_t frame) const { return velocity.data() + 3 * frame * particles; }
};

std::optional<SphFile> parseSphFile(const fs::path& path) {
    const std::vector<char> bytes = readBytes(path);
    std::size_t at = 0;
    const auto get = [&](void* out, std::size_t size) {
        if (bytes.size() - at < size) return false;
        std::memcpy(out, bytes.data() + at, size);
        at += size;
        return true;
    };
    char magic[8];
    std::uint32_t versionAndKeys[2];  // the key's values are the generator's business
    if (!get(magic, 8) || std::memcmp(magic, "PLUMESPH", 8) != 0) return std::nullopt;
    if (!get(versionAndKeys, 8)) return std::nullopt;
    std::vector<double> key(versionAndKeys[1]);
    std::uint64_t counts[2];
    if (!get(key.data(), 8 * key.size()) || !get(counts, 16)) return std::nullopt;
    SphFile file;
    file.particles = counts[0];
    file.times.resize(counts[1]);
    file.xyz.resize(3 * counts[0] * counts[1]);
    file.velocity.resize(file.xyz.size());
    for (std::size_t f = 0; f < counts[1]; ++f)
        if (!get(&file.times[f], 8) || !get(file.xyz.data() + 3 * f * counts[0], 12 * counts[0]) ||
            !get(file.velocity.data() + 3 * f * counts[0], 12 * counts[0]))
            return std::nullopt;
    std::uint64_t hash = 0xcbf29ce484222325ull, stored = 0;
    for (std::size_t i = 0; i < at; ++i)
        hash = (hash ^ static_cast<unsigned char>(bytes[i])) * 0x100000001b3ull;
    if (!get(&stored, 8) || stored != hash || at != bytes.size()) return std::nullopt;
    return file;
}

const SphFile& sharedSph() {
    static const SphFile sph = [] {
        sharedSequence();
        std::optional<SphFile> file = parseSphFile(cacheFile(sharedCacheDir()));
        return file ? *file : SphFile{};
    }();
    return sph;
}

bool insideTank(const float* p, double slack = 1e-5) {
    for (int a = 0; a < 3; ++a)
        if (!(p[a] >= -slack && p[a] <= kTank[a] + slack)) return false;
    return true;
}

double distance(const float* a, const float* b) {
    const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return std::sqrt(dx * dx + dy * dy + dz * dz);
}

TEST(DamBreak, CountsTimesAndEveryTracerFiniteInTheTank) {
    const Sequence& r = sharedSequence();
    ASSERT_EQ(r.times.size(), 41u);
    for (std::size_t k = 0; k < r.times.size(); ++k) {
        EXPECT_NEAR(r.times[k], kDuration * static_cast<double>(k) / 40.0, 1e-12);
        ASSERT_EQ(r.xyz[k].size(), 3u * 3000u);
        ASSERT_EQ(r.velocity[k].size(), 3u * 3000u);
        for (std::size_t i = 0; i < 3000; ++i) {
            ASSERT_TRUE(insideTank(&r.xyz[k][3 * i])) << "frame " << k << " tracer " << i;
            for (int a = 0; a < 3; ++a) ASSERT_TRUE(std::isfinite(r.velocity[k][3 * i + a]));
        }
    }
}

TEST(DamBreak, SeedRegionIsTheSphereCutToTheColumn) {
    const Sequence& r = sharedSequence();
    EXPECT_EQ(r.region.shape, "sphere");
    // Independently of the generator's closed form: the midpoint rule over (y, z) of the
    // half-sphere's depth sqrt(R^2 - dy^2 - dz^2) behind the front face, for 0 <= y <= W.
    const int n = 2000;
    const double dy = kTank[1] / n, dz = 2.0 * kSeedRadius / n;
    double volume = 0.0;
    for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
            const double y = (j + 0.5) * dy - kSeedCentre[1];
            const double z = (k + 0.5) * dz - kSeedRadius;
            const double d2 = kSeedRadius * kSeedRadius - y * y - z * z;
            if (d2 > 0.0) volume += std::sqrt(d2) * dy * dz;
        }
    EXPECT_NEAR(r.region.volume, volume, 1e-4 * volume);

    // Every tracer starts in the region, uniformly: the inner ball of radius R/2 (a half ball,
    // clear of the walls) holds its share of them.
    const std::vector<float>& start = r.xyz.front();
    const float centre[3] = {0.3f, 0.1f, 0.2f};
    std::size_t inner = 0;
    for (std::size_t i = 0; i < 3000; ++i) {
        const float* p = &start[3 * i];
        EXPECT_LE(distance(p, centre), kSeedRadius + 1e-6);
        EXPECT_LE(p[0], kColumnX + 1e-6);
        EXPECT_TRUE(insideTank(p, 0.0));
        inner += distance(p, centre) < 0.5 * kSeedRadius;
        EXPECT_EQ(r.velocity.front()[3 * i], 0.0f);  // the water starts at rest
    }
    const double share = 2.0 / 3.0 * std::numbers::pi * std::pow(0.5 * kSeedRadius, 3) / volume;
    EXPECT_NEAR(static_cast<double>(inner) / 3000.0, share, 4.0 * std::sqrt(share / 3000.0));
}

TEST(DamBreak, SameSeedSameFramesOtherSeedOtherFrames) {
    const Sequence& first = sharedSequence();
    EXPECT_TRUE(same(generateSequence(options(sharedCacheDir())), first));
    const Sequence other = generateSequence(options(sharedCacheDir(), 3000, 41, 8));
    EXPECT_TRUE(other.xyz.front() != first.xyz.front());
    EXPECT_TRUE(other.xyz.back() != first.xyz.back());
}

TEST(DamBreak, MoreStepsSampleTheSameMotion) {
    // 16 steps land between the SPH frames (every 2/15 s), 201 steps on them; every third
    // frame of the first is a frame of the second.
    const Sequence coarse = generateSequence(options(sharedCacheDir(), 3000, 16));
    const Sequence dense = generateSequence(options(sharedCacheDir(), 3000, 201));
    ASSERT_EQ(coarse.times.size(), 16u);
    ASSERT_EQ(dense.times.size(), 201u);
    EXPECT_DOUBLE_EQ(dense.times.back(), kDuration);
    for (std::size_t k = 3; k < 16; k += 3) {
        const std::size_t j = 40 * k / 3;
        ASSERT_NEAR(coarse.times[k], dense.times[j], 1e-12);
        double sum = 0.0, most = 0.0;
        for (std::size_t i = 0; i < 3000; ++i) {
            const double d = distance(&coarse.xyz[k][3 * i], &dense.xyz[j][3 * i]);
            sum += d;
            most = std::max(most, d);
        }
        EXPECT_LT(sum / 3000.0, 1e-3) << "t = " << coarse.times[k];
        EXPECT_LT(most, 0.02) << "t = " << coarse.times[k];
    }
}

TEST(DamBreak, TracersStayInTheWaterAndRideTheSurge) {
    const Sequence& r = sharedSequence();
    const SphFile& sph = sharedSph();
    ASSERT_EQ(sph.particles, kSphParticles);
    double frontAtImpact = 0.0, runUp = 0.0;
    for (std::size_t k = 0; k < r.times.size(); ++k) {
        const std::size_t f = 5 * k;  // output every 0.05 s, SPH frames every 0.01 s
        ASSERT_NEAR(sph.times[f], r.times[k], 1e-9);
        std::size_t far = 0;
        for (std::size_t i = 0; i < 3000; ++i) {
            const float* p = &r.xyz[k][3 * i];
            double nearest = 1e9;
            for (std::size_t j = 0; j < sph.particles; ++j)
                nearest = std::min(nearest, distance(p, sph.x(f) + 3 * j));
            far += nearest > 2.0 * kH;
            if (k == 10) frontAtImpact = std::max<double>(frontAtImpact, p[0]);  // t = 0.5 s
            if (r.times[k] > 0.55 && r.times[k] < 1.15 && p[0] > 1.4)
                runUp = std::max<double>(runUp, p[2]);
        }
        // Only spray thrown off the run-up sheet may leave the water, and for a moment.
        EXPECT_LE(far, 30u) << "t = " << r.times[k];
    }
    EXPECT_GT(frontAtImpact, 1.5);  // the surge has reached the far wall
    EXPECT_GT(runUp, kColumnZ);     // and climbs it higher than the column was
}

TEST(DamBreak, ProgressCountsEveryFrame) {
    DemoOptions o = options(sharedCacheDir(), 200, 5);
    std::vector<std::size_t> done;
    o.progress = [&](std::size_t d, std::size_t total) {
        EXPECT_EQ(total, 5u);
        done.push_back(d);
    };
    generateSequence(o);
    EXPECT_EQ(done, (std::vector<std::size_t>{1, 2, 3, 4, 5}));
}

TEST(DamBreak, UnusableCacheFolderThrows) {
    const ScratchDir dir;
    const fs::path file = dir.path / "not-a-folder";
    writeBytes(file, {'x'}, 1);
    EXPECT_THROW(generateSequence(options(file, 10, 2)), plume::Error);
    EXPECT_THROW(generateSequence(options(file / "cache", 10, 2)), plume::Error);
}

TEST(DamBreakSph, SurgeFrontRunsLikeMartinAndMoyce) {
    // Martin & Moyce (1952), column height 2a: front Z = x / a at T = t sqrt(2g / a), as
    // tabulated by Koshizuka & Oka (1996). Without the gate and floor friction of the
    // experiment, SPH runs a little ahead.
    const double table[][2] = {{0.84, 1.22}, {1.19, 1.44}, {1.43, 1.67}, {1.63, 1.89}, {1.83, 2.11},
                               {1.98, 2.33}, {2.20, 2.56}, {2.32, 2.78}, {2.51, 3.00}, {2.65, 3.22},
                               {2.83, 3.44}, {2.98, 3.67}, {3.11, 3.89}, {3.33, 4.11}};
    const SphFile& sph = sharedSph();
    ASSERT_EQ(sph.times.size(), kSphFrames);
    int compared = 0;
    double reached = -1.0;
    for (std::size_t f = 0; f < kSphFrames; ++f) {
        double front = 0.0;
        for (std::size_t i = 0; i < sph.particles; ++i)
            front = std::max<double>(front, sph.x(f)[3 * i]);
        if (reached < 0.0 && front > kTank[0] - 0.05) reached = sph.times[f];
        const double t = sph.times[f] * std::sqrt(2.0 * kGravity / kColumnX);
        for (std::size_t j = 0; j + 1 < std::size(table); ++j) {
            const double* a = table[j];
            const double* b = table[j + 1];
            if (t < a[0] || t > b[0]) continue;
            const double z = a[1] + (b[1] - a[1]) * (t - a[0]) / (b[0] - a[0]);
            EXPECT_GT(front / kColumnX, 0.95 * z) << "t = " << sph.times[f];
            EXPECT_LT(front / kColumnX, 1.3 * z) << "t = " << sph.times[f];
            ++compared;
            break;
        }
    }
    EXPECT_GE(compared, 25);
    EXPECT_GT(reached, 0.4);  // the far wall, 4.3 a downstream
    EXPECT_LT(reached, 0.6);
}

TEST(DamBreakSph, ColumnFallsRunsUpTheFarWallAndReturns) {
    const SphFile& sph = sharedSph();
    ASSERT_EQ(sph.times.size(), kSphFrames);
    double previous = kColumnZ, runUp = 0.0, returned = 0.0, halfSecond = 0.0;
    for (std::size_t f = 0; f < kSphFrames; ++f) {
        double back = 0.0;
        for (std::size_t i = 0; i < sph.particles; ++i) {
            const float* p = sph.x(f) + 3 * i;
            if (p[0] < 0.1) back = std::max<double>(back, p[2]);
            if (p[0] > 1.4 && sph.times[f] < 1.2) runUp = std::max<double>(runUp, p[2]);
        }
        if (sph.times[f] <= 1.5) {
            EXPECT_LE(back, previous + 0.005) << "t = " << sph.times[f];
        }
        if (f == 50) halfSecond = back;
        if (sph.times[f] >= 1.6) returned = std::max(returned, back);
        previous = back;
    }
    EXPECT_LT(halfSecond, 0.4 * kColumnZ);  // the column has slumped
    EXPECT_GT(runUp, kColumnZ);             // the surge climbs the far wall
    EXPECT_GT(returned, 0.5 * kColumnZ);    // and the reflected wave comes back
}

TEST(DamBreakSph, NoParticleLostAndEnergyRisesThenDecays) {
    const SphFile& sph = sharedSph();
    ASSERT_EQ(sph.particles, kSphParticles);
    ASSERT_EQ(sph.times.size(), kSphFrames);
    std::vector<double> kinetic, total;  // per unit mass
    for (std::size_t f = 0; f < kSphFrames; ++f) {
        EXPECT_NEAR(sph.times[f], kDuration * static_cast<double>(f) / 200.0, 1e-12);
        double k = 0.0, potential = 0.0;
        for (std::size_t i = 0; i < sph.particles; ++i) {
            const float* v = sph.v(f) + 3 * i;
            ASSERT_TRUE(insideTank(sph.x(f) + 3 * i)) << "frame " << f << " particle " << i;
            ASSERT_TRUE(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]));
            k += 0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / kSphParticles;
            potential += kGravity * sph.x(f)[3 * i + 2] / kSphParticles;
        }
        kinetic.push_back(k);
        total.push_back(k + potential);
    }
    const auto peak = std::max_element(kinetic.begin(), kinetic.end());
    const double peakTime = sph.times[static_cast<std::size_t>(peak - kinetic.begin())];
    EXPECT_EQ(kinetic.front(), 0.0);
    EXPECT_GT(peakTime, 0.35);  // gravity feeds the surge until it hits the far wall
    EXPECT_LT(peakTime, 0.6);
    EXPECT_LT(kinetic.back(), 0.25 * *peak);
    for (std::size_t f = 0; f < kSphFrames; ++f)
        EXPECT_LE(total[f], 1.005 * total.front()) << "t = " << sph.times[f];
    EXPECT_LT(total.back(), 0.6 * total.front());  // the impacts dissipate
}

/// Copies the first `share` of the shared cache file into `dir` as `file`; returns all of it.
std::vector<char> seedCache(const fs::path& dir, double share, fs::path& file) {
    sharedSequence();
    const fs::path shared = cacheFile(sharedCacheDir());
    const std::vector<char> bytes = readBytes(shared);
    file = dir / shared.filename();
    writeBytes(file, bytes, static_cast<std::size_t>(share * static_cast<double>(bytes.size())));
    return bytes;
}

TEST(DamBreakCache, IsReadNotRewrittenAndACorruptFileIsRecomputed) {
    const ScratchDir dir;
    fs::path file;
    const std::vector<char> bytes = seedCache(dir.path, 1.0, file);
    const DemoOptions o = options(dir.path, 500, 11);
    const Sequence reference = generateSequence(options(sharedCacheDir(), 500, 11));

    const auto written = fs::last_write_time(file);
    const Sequence cached = generateSequence(o);
    EXPECT_EQ(fs::last_write_time(file), written);
    EXPECT_TRUE(same(cached, reference));

    std::vector<char> corrupt = bytes;
    corrupt[corrupt.size() / 2] ^= 0x40;  // one bit in the middle of the frames
    writeBytes(file, corrupt, corrupt.size());
    const Sequence recomputed = generateSequence(o);
    EXPECT_TRUE(same(recomputed, reference));
    EXPECT_TRUE(readBytes(file) == bytes);
    EXPECT_EQ(filesContaining(dir.path, "").size(), 1u);  // no temporary file left behind

    const Sequence again = generateSequence(o);
    EXPECT_TRUE(same(again, reference));
    EXPECT_LT(cached.seconds, recomputed.seconds / 3.0);
    EXPECT_LT(again.seconds, recomputed.seconds / 3.0);
    RecordProperty("sph_seconds", std::to_string(recomputed.seconds));
    RecordProperty("cached_seconds", std::to_string(again.seconds));
}

TEST(DamBreakCache, TruncatedFileIsRecomputed) {
    const ScratchDir dir;
    fs::path file;
    const std::vector<char> bytes = seedCache(dir.path, 0.5, file);
    const Sequence recomputed = generateSequence(options(dir.path, 500, 11));
    EXPECT_TRUE(same(recomputed, generateSequence(options(sharedCacheDir(), 500, 11))));
    EXPECT_TRUE(readBytes(file) == bytes);
}

}  // namespace
