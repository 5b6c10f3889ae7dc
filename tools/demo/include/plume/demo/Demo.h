// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace plume::demo {

/// One built-in demo sequence, imitating a dataset of the first paper.
struct DemoSpec {
    std::string name;         ///< "karman", "jet", "dambreak"
    std::size_t particles;    ///< default count (the paper's)
    std::size_t steps;        ///< default number of output steps
    std::string description;  ///< one line: the phenomenon and the model
    /// Written by `plume demo` without names. False for the synthetic benchmark flow, whose
    /// purpose is size (gigabytes), not a picture of a phenomenon.
    bool inDefaultSet = true;
};

/// The built-in demos, in a fixed order.
const std::vector<DemoSpec>& demos();

/// Where the particles were seeded; its volume sets the KDE radius (r0 = cbrt(3V/4πN)).
struct SeedRegion {
    std::string shape;   ///< "cylinder", "sphere", "box", ...
    double volume = 0;   ///< in the sequence's length unit cubed
    std::string detail;  ///< centre and size, human-readable
};

/// One output frame: particle i is row i in every frame (ids are stable).
struct Frame {
    double time = 0;
    std::span<const float> xyz;       ///< 3 per particle
    std::span<const float> velocity;  ///< 3 per particle
};

using FrameSink = std::function<void(const Frame&)>;

struct DemoOptions {
    std::size_t particles = 0;  ///< 0: the demo's default
    std::size_t steps = 0;      ///< 0: the demo's default
    std::uint64_t seed = 1;     ///< same seed, same files
    /// Where a demo may keep an expensive simulation between runs (the dam break's SPH run).
    std::filesystem::path cacheDir;
    /// Datasets chunked by this many rows (0: contiguous), as a simulation code might write.
    std::size_t chunkRows = 0;
    /// Synthetic flow only: also write velocity_0..2 (else positions and ids, 20 B/particle).
    /// The other demos always write speed and velocity.
    bool velocity = false;
    /// Called after each frame with (frames done, frames total); may be empty.
    std::function<void(std::size_t, std::size_t)> progress;
};

/// Runs demo `name` and hands each frame to `sink`, in time order. Throws plume::Error for
/// an unknown name or invalid options.
SeedRegion generate(std::string_view name, const DemoOptions& options, const FrameSink& sink);

/// Writes `outDir/<name>.h5part`: x, y, z, id, speed, velocity_0..2 per step (the synthetic
/// flow: x, y, z, id, and velocity_0..2 when asked), and the file attributes SeedVolume,
/// SeedShape, SeedRegion, DemoName, DemoSeed, DemoModel.
/// Returns the path written. Throws plume::Error.
std::filesystem::path writeDemo(std::string_view name, const DemoOptions& options,
                                const std::filesystem::path& outDir);

/// Default folder for demo simulation caches: $XDG_CACHE_HOME/plume/demo or ~/.cache/plume/demo.
std::filesystem::path defaultCacheDir();

}  // namespace plume::demo
