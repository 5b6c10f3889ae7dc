// SPDX-License-Identifier: MIT
#include "plume/demo/Demo.h"

#include <cmath>
#include <cstdlib>

#include "Generators.h"
#include "Synthetic.h"
#include "plume/Error.h"
#include "plume/ingest/H5PartWriter.h"

namespace plume::demo {

const std::vector<DemoSpec>& demos() {
    static const std::vector<DemoSpec> list = {
        {"karman", 47785, 60,
         "Karman vortex street: particles seeded in a cylinder just past a circular obstacle, "
         "advected (RK4) by potential flow past the cylinder plus alternately shed point "
         "vortices with their circle-theorem images"},
        {"jet", 296060, 60,
         "Jet: four inflow streams at the floor (self-similar round jets, tilted inward) merge "
         "into a rising plume headed by a vortex ring; particles seeded in a sphere near the "
         "inflows"},
        {"dambreak", 98778, 60,
         "Dam break: a water column collapses under gravity (weakly compressible SPH, cached "
         "after the first run); tracers seeded in a sphere near the water front"},
        {"synthetic", 1000000, 100,
         "Synthetic benchmark flow, not a simulation: a torus of particles in clumps on a "
         "uniform background, sheared by a steady differential swirl with closed-form "
         "trajectories, so that any step of any size is computed independently, in parallel",
         false},
    };
    return list;
}

namespace {

const DemoSpec& findSpec(std::string_view name) {
    for (const DemoSpec& spec : demos())
        if (spec.name == name) return spec;
    std::string known;
    for (const DemoSpec& spec : demos()) known += (known.empty() ? "" : ", ") + spec.name;
    throw plume::UsageError("unknown demo '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace

std::filesystem::path defaultCacheDir() {
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
        return std::filesystem::path(xdg) / "plume" / "demo";
    if (const char* home = std::getenv("HOME"); home && *home)
        return std::filesystem::path(home) / ".cache" / "plume" / "demo";
    return std::filesystem::temp_directory_path() / "plume-demo-cache";
}

SeedRegion generate(std::string_view name, const DemoOptions& options, const FrameSink& sink) {
    const DemoSpec& spec = findSpec(name);
    DemoOptions resolved = options;
    if (resolved.particles == 0) resolved.particles = spec.particles;
    if (resolved.steps == 0) resolved.steps = spec.steps;
    if (resolved.cacheDir.empty()) resolved.cacheDir = defaultCacheDir();
    if (resolved.particles > (std::size_t(1) << 31))
        throw plume::Error("demo '" + spec.name + "': --particles above 2^31 is not supported");
    if (spec.name == "karman") return generateKarman(resolved, sink);
    if (spec.name == "jet") return generateJet(resolved, sink);
    if (spec.name == "synthetic") return generateSynthetic(resolved, sink);
    return generateDamBreak(resolved, sink);
}

namespace {

SeedRegion writeSyntheticDemo(const DemoSpec& spec, const DemoOptions& options,
                              ingest::H5PartWriter& writer) {
    DemoOptions resolved = options;
    if (resolved.particles == 0) resolved.particles = spec.particles;
    if (resolved.steps == 0) resolved.steps = spec.steps;
    if (resolved.particles > (std::size_t(1) << 31))
        throw plume::Error("demo 'synthetic': --particles above 2^31 is not supported");
    writeSynthetic(resolved, writer);
    return syntheticSeedRegion();
}

SeedRegion writeModelDemo(std::string_view name, const DemoOptions& options,
                          ingest::H5PartWriter& writer) {
    const DemoSpec& spec = findSpec(name);
    std::vector<std::int64_t> ids;
    std::vector<float> speed;
    std::size_t stepNumber = 0;
    // Progress is reported per frame written, so generators need not report it themselves.
    DemoOptions quiet = options;
    quiet.progress = nullptr;
    const std::size_t total = options.steps ? options.steps : spec.steps;
    SeedRegion seed = generate(name, quiet, [&](const Frame& frame) {
        const std::size_t n = frame.xyz.size() / 3;
        if (ids.size() != n) {
            ids.resize(n);
            for (std::size_t i = 0; i < n; ++i) ids[i] = static_cast<std::int64_t>(i);
        }
        speed.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const float* v = frame.velocity.data() + 3 * i;
            speed[i] = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        }
        const ingest::H5PartWriter::Field fields[] = {
            {"speed", 1, speed},
            {"velocity", 3, frame.velocity},
        };
        writer.writeStep(stepNumber++, frame.time, frame.xyz, ids, fields);
        if (options.progress) options.progress(stepNumber, total);
    });
    return seed;
}

}  // namespace

std::filesystem::path writeDemo(std::string_view name, const DemoOptions& options,
                                const std::filesystem::path& outDir) {
    const DemoSpec& spec = findSpec(name);
    std::error_code ec;
    std::filesystem::create_directories(outDir, ec);
    if (ec)
        throw plume::Error("cannot create output folder '" + outDir.string() +
                           "': " + ec.message());
    const std::filesystem::path path = outDir / (spec.name + ".h5part");
    ingest::H5PartWriter writer(path);
    writer.setChunkRows(options.chunkRows);
    const SeedRegion seed = spec.name == "synthetic" ? writeSyntheticDemo(spec, options, writer)
                                                     : writeModelDemo(name, options, writer);
    writer.setFileAttribute("SeedVolume", seed.volume);
    writer.setFileAttribute("SeedShape", seed.shape);
    writer.setFileAttribute("SeedRegion", seed.detail);
    writer.setFileAttribute("DemoName", spec.name);
    writer.setFileAttribute("DemoSeed", static_cast<double>(options.seed));
    writer.setFileAttribute("DemoModel", spec.description);
    // The view that shows the phenomenon (issue 19), read by `plume render` and `plume view`
    // when no direction is given: the street from above, the dam break from the side; framed
    // over all steps, as each flow spreads far beyond its seed.
    if (spec.name == "karman") writer.setFileAttribute("PlumeView", std::string("-z"));
    if (spec.name == "dambreak") writer.setFileAttribute("PlumeView", std::string("+y"));
    writer.setFileAttribute("PlumeFrame", std::string("range"));
    writer.commit();
    return path;
}

}  // namespace plume::demo
