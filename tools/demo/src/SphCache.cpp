// SPDX-License-Identifier: MIT
// The SPH cache file, in the host's byte order (docs/demos/dambreak.md); a file from a host of
// the other order fails the version check and is recomputed:
//   char[8]  magic "PLUMESPH"
//   uint32   format and model version (kSphCacheVersion)
//   uint32   K, then K doubles: SphParams::key()
//   uint64   particles N, uint64 frames F
//   F times: double time, float[3N] positions, float[3N] velocities
//   uint64   FNV-1a 64 of every byte before it
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "SphModel.h"
#include "plume/Error.h"
#include "plume/Hash.h"

namespace plume::demo {
namespace {

constexpr char kMagic[8] = {'P', 'L', 'U', 'M', 'E', 'S', 'P', 'H'};

template <class T>
void put(std::vector<unsigned char>& out, const T* values, std::size_t count) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(values);
    out.insert(out.end(), bytes, bytes + sizeof(T) * count);
}

/// Reads the file front to back; every read is bounds-checked, so a truncated file fails.
class Reader {
  public:
    explicit Reader(const std::vector<unsigned char>& bytes) : mBytes(bytes) {}
    template <class T>
    bool get(T* values, std::size_t count) {
        const std::size_t size = sizeof(T) * count;
        if (mBytes.size() - mAt < size) return false;
        std::memcpy(values, mBytes.data() + mAt, size);
        mAt += size;
        return true;
    }
    std::size_t at() const { return mAt; }

  private:
    const std::vector<unsigned char>& mBytes;
    std::size_t mAt = 0;
};

std::vector<unsigned char> serialise(const SphParams& params, const SphFrames& frames) {
    const std::vector<double> key = params.key();
    const auto keyCount = static_cast<std::uint32_t>(key.size());
    const std::uint64_t counts[2] = {frames.particles, frames.frameCount()};
    std::vector<unsigned char> out;
    out.reserve(64 + 8 * key.size() + frames.frameCount() * (8 + 24 * frames.particles));
    put(out, kMagic, 8);
    put(out, &kSphCacheVersion, 1);
    put(out, &keyCount, 1);
    put(out, key.data(), key.size());
    put(out, counts, 2);
    for (std::size_t f = 0; f < frames.frameCount(); ++f) {
        put(out, &frames.times[f], 1);
        put(out, frames.positionsAt(f), 3 * frames.particles);
        put(out, frames.velocitiesAt(f), 3 * frames.particles);
    }
    const std::uint64_t checksum = fnv1a(out.data(), out.size(), kFnvOffsetPublished);
    put(out, &checksum, 1);
    return out;
}

/// A name no other writer of the same cache file uses at the same time: random bits, the
/// clock and the thread, in case the random device is a fixed sequence.
std::string uniqueSuffix() {
    const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
    const std::size_t thread = std::hash<std::thread::id>{}(std::this_thread::get_id());
    const std::uint64_t bits = (std::uint64_t{std::random_device{}()} << 32) ^
                               static_cast<std::uint64_t>(now) ^
                               (static_cast<std::uint64_t>(thread) << 1);
    char text[20];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(bits));
    return text;
}

/// Removes the temporary file unless it was renamed into place.
struct TemporaryFile {
    std::filesystem::path path;
    bool committed = false;
    ~TemporaryFile() {
        std::error_code ignored;
        if (!committed) std::filesystem::remove(path, ignored);
    }
};

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
    throw plume::Error("dam-break SPH cache '" + path.string() + "': " + what);
}

}  // namespace

std::filesystem::path sphCachePath(const SphParams& p, const std::filesystem::path& dir) {
    char name[256];
    std::snprintf(name, sizeof name,
                  "dambreak-sph-v%u-tank%gx%gx%g-col%gx%g-dx%g-h%g-c%g-visc%g-delta%g-g%g-"
                  "rho%g-cfl%g-t%g-f%u.bin",
                  kSphCacheVersion, p.tankX, p.tankY, p.tankZ, p.columnX, p.columnZ, p.spacing,
                  p.smoothing, p.soundSpeed, p.viscosity, p.diffusion, p.gravity, p.restDensity,
                  p.courant, p.duration, p.frames);
    return dir / name;
}

std::optional<SphFrames> readSphCache(const SphParams& params, const std::filesystem::path& path) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) return std::nullopt;
    std::vector<unsigned char> bytes(size);
    std::ifstream in(path, std::ios::binary);
    if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size)))
        return std::nullopt;

    Reader reader(bytes);
    char magic[8];
    std::uint32_t version = 0, keyCount = 0;
    if (!reader.get(magic, 8) || std::memcmp(magic, kMagic, 8) != 0) return std::nullopt;
    if (!reader.get(&version, 1) || version != kSphCacheVersion) return std::nullopt;
    const std::vector<double> expected = params.key();
    std::vector<double> key(expected.size());
    if (!reader.get(&keyCount, 1) || keyCount != expected.size()) return std::nullopt;
    if (!reader.get(key.data(), key.size()) || key != expected) return std::nullopt;
    std::uint64_t counts[2];
    if (!reader.get(counts, 2) || counts[0] != params.particleCount() || counts[1] != params.frames)
        return std::nullopt;

    SphFrames frames;
    frames.particles = params.particleCount();
    frames.times.resize(params.frames);
    frames.xyz.resize(3 * frames.particles * params.frames);
    frames.velocity.resize(frames.xyz.size());
    for (std::size_t f = 0; f < params.frames; ++f) {
        const std::size_t offset = 3 * f * frames.particles;
        if (!reader.get(&frames.times[f], 1) ||
            !reader.get(frames.xyz.data() + offset, 3 * frames.particles) ||
            !reader.get(frames.velocity.data() + offset, 3 * frames.particles))
            return std::nullopt;
    }
    const std::size_t payload = reader.at();
    std::uint64_t checksum = 0;
    if (!reader.get(&checksum, 1) || reader.at() != bytes.size()) return std::nullopt;
    if (checksum != fnv1a(bytes.data(), payload, kFnvOffsetPublished)) return std::nullopt;
    return frames;
}

SphFrames loadOrRunSph(const SphParams& params, const std::filesystem::path& dir) {
    const std::filesystem::path path = sphCachePath(params, dir);
    if (auto cached = readSphCache(params, path)) return std::move(*cached);

    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir))
        fail(dir, "cannot create the folder" + (ec ? ": " + ec.message() : std::string()));
    // Open the temporary file before the long run, so an unwritable folder fails at once.
    TemporaryFile temporary{path.string() + ".tmp-" + uniqueSuffix()};
    std::ofstream out(temporary.path, std::ios::binary | std::ios::trunc);
    if (!out) fail(temporary.path, "cannot write in the cache folder");

    SphFrames frames = runSph(params);
    const std::vector<unsigned char> bytes = serialise(params, frames);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) fail(temporary.path, "write failed");
    std::filesystem::rename(temporary.path, path, ec);
    if (ec) fail(path, "cannot rename the new file into place: " + ec.message());
    temporary.committed = true;
    return frames;
}

}  // namespace plume::demo
