// SPDX-License-Identifier: MIT
// plume demo: writes the built-in demo sequences as H5Part files.
#include <unistd.h>
#include <chrono>
#include <cstdio>

#include "Commands.h"
#include "OutputGuard.h"
#include "plume/Error.h"
#include "plume/cache/DiskCache.h"
#include "plume/demo/Demo.h"

namespace plume::cli {

namespace {

/// Whether `path` is a file an earlier `plume demo NAME` wrote (its DemoName attribute says
/// `name`); nullopt when it is, else why not.
std::optional<std::string> notOurDemo(const std::filesystem::path& path, const std::string& name) {
    try {
        for (const auto& [key, value] : ingest::Dataset::open(path.string()).properties())
            if (key == "DemoName")
                return value == name ? std::nullopt
                                     : std::optional<std::string>("it is the " + value + " demo");
        return "it has no DemoName attribute";
    } catch (const std::exception&) {
        return "it is not an H5Part file Plume wrote";
    }
}

}  // namespace

void addDemoCommand(CLI::App& app, int& exitCode) {
    struct Args {
        std::vector<std::string> names;
        std::size_t particles = 0, steps = 0;
        std::uint64_t seed = 1;
        std::string out = "plume-demo";
        std::size_t chunkRows = 0;
        bool velocity = false;
        bool quiet = false;
    };
    auto args = std::make_shared<Args>();
    std::string known;
    for (const demo::DemoSpec& d : demo::demos()) known += (known.empty() ? "" : ", ") + d.name;
    CLI::App* cmd =
        app.add_subcommand("demo", "Write the built-in demo sequences as H5Part (" + known + ")");
    cmd->add_option("NAME", args->names,
                    "Which demos (default: all but 'synthetic', the benchmark generator)");
    cmd->add_option("--particles", args->particles, "Particle count (default: the paper's)");
    cmd->add_option("--steps", args->steps, "Number of steps (default: each demo's)");
    cmd->add_option("--seed", args->seed, "Random seed; the same seed gives the same files");
    cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
    cmd->add_option("--chunk-rows", args->chunkRows,
                    "Store datasets chunked, this many rows per chunk (default: contiguous)");
    cmd->add_flag(
        "--velocity", args->velocity,
        "synthetic: also write velocity_0..2 (default: positions and ids, 20 B/particle)");
    cmd->add_flag("--quiet", args->quiet, "No progress output");
    cmd->callback([args, &exitCode] {
        std::vector<std::string> names = args->names;
        if (names.empty())
            for (const demo::DemoSpec& d : demo::demos())
                if (d.inDefaultSet) names.push_back(d.name);
        for (const std::string& name : names) {  // every name known before anything is written
            std::string knownNames;
            bool found = false;
            for (const demo::DemoSpec& d : demo::demos())
                found = found || d.name == name,
                knownNames += (knownNames.empty() ? "" : ", ") + d.name;
            if (!found)
                throw plume::UsageError("unknown demo '" + name + "' (known: " + knownNames + ")");
        }
        // Before any demo runs (issue 12): the folder must take files, lie outside the cache (the
        // dam break keeps its SPH run there) and hold no file of that name but an earlier demo's.
        const OutputGuard guard({}, cache::DiskCache::defaultRoot());
        guard.checkFolder({"--out", "the demo folder", args->out});
        for (const std::string& name : names) {
            const std::filesystem::path path =
                std::filesystem::path(args->out) / (name + ".h5part");
            guard.checkFile({"--out", "the demo file", path}, false);
            std::error_code ec;
            if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) continue;
            if (const auto why = notOurDemo(path, name))
                throw plume::Error("--out " + args->out + ": refused: " + path.string() +
                                   " exists and is not an earlier output of plume demo " + name +
                                   " (" + *why + "); nothing was written");
        }
        for (const std::string& name : names) {
            demo::DemoOptions o;
            o.particles = args->particles;
            o.steps = args->steps;
            o.seed = args->seed;
            o.chunkRows = args->chunkRows;
            o.velocity = args->velocity;
            // Progress only on a terminal; logs get the one summary line.
            if (!args->quiet && ::isatty(2))
                o.progress = [&name](std::size_t done, std::size_t total) {
                    std::fprintf(stderr, "\r%s: step %zu/%zu", name.c_str(), done, total);
                    if (done == total) std::fprintf(stderr, "\n");
                };
            const auto t0 = std::chrono::steady_clock::now();
            const std::filesystem::path path = demo::writeDemo(name, o, args->out);
            const double secs =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            std::error_code ec;
            const double bytes = double(std::filesystem::file_size(path, ec));
            std::printf("wrote %s (%.1f s, %.2f GB, %.2f GB/s)\n", path.string().c_str(), secs,
                        ec ? 0.0 : bytes / 1e9, ec || secs <= 0 ? 0.0 : bytes / 1e9 / secs);
        }
        exitCode = 0;
    });
}

}  // namespace plume::cli
