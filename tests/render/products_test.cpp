// SPDX-License-Identifier: MIT
// Effects on demand (issue 6): for given scenes, the products each step is baked with, read
// from the baker's own counters and the step it hands out; and toggling one effect never
// rebakes the others (they come from the disk cache).
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "TestFiles.h"
#include "plume/cache/StepBaker.h"
#include "plume/ingest/H5PartWriter.h"
#include "plume/render/Products.h"

namespace fs = std::filesystem;
using namespace plume;

namespace {

std::string writeCloud(const test::TempDir& dir) {
    const std::string path = dir.file("cloud.h5part");
    ingest::H5PartWriter w(path);
    w.setFileAttribute("SeedVolume", 1.0);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const std::size_t n = 1500;
    std::vector<float> xyz(3 * n), speed(n);
    std::vector<std::int64_t> ids(n);
    for (std::size_t s = 0; s < 2; ++s) {
        for (std::size_t i = 0; i < n; ++i) {
            ids[i] = std::int64_t(i);
            for (int a = 0; a < 3; ++a) xyz[3 * i + std::size_t(a)] = u(rng);
            speed[i] = u(rng);
        }
        const ingest::H5PartWriter::Field fields[] = {{"speed", 1, speed}};
        w.writeStep(s, 0.1 * double(s), std::span<const float>(xyz), ids, fields);
    }
    w.commit();
    return path;
}

struct Counts {
    std::size_t density, gradient, particles, occlusion, occlusionDensity;
    bool operator==(const Counts&) const = default;
};
std::ostream& operator<<(std::ostream& o, const Counts& c) {
    return o << "{density " << c.density << ", gradient " << c.gradient << ", particles "
             << c.particles << ", occlusion " << c.occlusion << ", density for AO "
             << c.occlusionDensity << "}";
}

struct Fixture {
    test::TempDir dir;
    ingest::Dataset ds = ingest::Dataset::open(writeCloud(dir));
    ingest::BakePlan plan = ingest::planBake(ds, {.k = 6.0});

    /// Bakes step 0 for `scene` into the disk cache at `cache`; returns the work done.
    Counts bake(const render::Scene& scene, const fs::path& cache,
                cache::StepOutcome* out = nullptr) {
        cache::DiskCache disk(cache);
        cache::StepBaker baker(ds, plan, {render::productsFor(scene, plan), kernels::Backend::Tbb},
                               &disk);
        cache::StepOutcome o = baker.get(0);
        if (out) *out = std::move(o);
        return {baker.densityBakes(), baker.gradientBakes(), baker.particleProducts(),
                baker.occlusionBakes(), baker.occlusionDensityBakes()};
    }
};

render::Scene volume(render::Shading shading, bool silhouettes = false) {
    render::Scene s;
    s.shading = shading;
    s.silhouettes = silhouettes;
    return s;
}

}  // namespace

TEST(EffectsOnDemand, EachSceneBakesOnlyWhatItDraws) {
    Fixture f;
    struct Case {
        const char* name;
        render::Scene scene;
        Counts want;
    };
    std::vector<Case> cases;
    cases.push_back({"volume, unshaded", volume(render::Shading::None), {1, 0, 0, 0, 0}});
    cases.push_back({"volume, Phong", volume(render::Shading::Phong), {1, 1, 0, 0, 0}});
    cases.push_back({"volume, Gooch", volume(render::Shading::Gooch), {1, 1, 0, 0, 0}});
    cases.push_back(
        {"volume, unshaded, silhouettes", volume(render::Shading::None, true), {1, 1, 0, 0, 0}});
    render::Scene ao = volume(render::Shading::None);
    ao.ambientOcclusion.enabled = true;
    cases.push_back({"volume, unshaded, AO", ao, {1, 0, 0, 1, 0}});
    render::Scene spheres;
    spheres.mode = render::RenderMode::Spheres;
    spheres.particles.colourAttribute = "speed";
    cases.push_back({"spheres", spheres, {0, 0, 1, 0, 0}});
    render::Scene points = spheres;
    points.mode = render::RenderMode::Points;
    cases.push_back({"points", points, {0, 0, 1, 0, 0}});
    render::Scene spheresAo = spheres;
    spheresAo.ambientOcclusion.enabled = true;
    cases.push_back({"spheres, AO (a density for the AO alone)", spheresAo, {0, 0, 1, 1, 1}});

    for (std::size_t i = 0; i < cases.size(); ++i) {
        const Case& c = cases[i];
        cache::StepOutcome out;
        const Counts got = f.bake(c.scene, f.dir.path() / ("cache" + std::to_string(i)), &out);
        EXPECT_EQ(got, c.want) << c.name;
        // What the step holds (and so what the memory budget and the GPU upload count) matches.
        EXPECT_EQ(out.step.blocks.blockCount() > 0, c.want.density > 0) << c.name;
        EXPECT_EQ(out.step.hasGradient, c.want.gradient > 0) << c.name;
        EXPECT_EQ(out.step.blocks.gradient.empty(), c.want.gradient == 0) << c.name;
        EXPECT_EQ(out.step.particles.has_value(), c.want.particles > 0) << c.name;
        EXPECT_EQ(out.step.occlusion.has_value(), c.want.occlusion > 0) << c.name;
        EXPECT_FALSE(out.step.arrows.has_value()) << c.name << ": arrows are never asked for here";
    }
}

TEST(EffectsOnDemand, TogglingAnEffectNeverRebakesTheOthers) {
    Fixture f;
    const fs::path cache = f.dir.path() / "cache";
    render::Scene s = volume(render::Shading::None);
    EXPECT_EQ(f.bake(s, cache), (Counts{1, 0, 0, 0, 0}));
    // Render settings only: colour map, emphasis, ray step, background. Nothing is baked.
    s.colourMap = "magma", s.emphasis = {0.2, 0.6, 0.7, 0.1}, s.rayStep = 0.5,
    s.background = {0, 0, 0};
    EXPECT_EQ(f.bake(s, cache), (Counts{0, 0, 0, 0, 0}));
    // AO on: only the AO is computed, from the density on disk.
    s.ambientOcclusion.enabled = true;
    EXPECT_EQ(f.bake(s, cache), (Counts{0, 0, 0, 1, 0}));
    // AO strength is a render setting; AO off again: nothing at all.
    s.ambientOcclusion.strength = 0.3;
    EXPECT_EQ(f.bake(s, cache), (Counts{0, 0, 0, 0, 0}));
    s.ambientOcclusion.enabled = false;
    EXPECT_EQ(f.bake(s, cache), (Counts{0, 0, 0, 0, 0}));
    // Spheres: the particles are read; the density stays on disk, untouched.
    render::Scene spheres = s;
    spheres.mode = render::RenderMode::Spheres;
    EXPECT_EQ(f.bake(spheres, cache), (Counts{0, 0, 1, 0, 0}));
    // Shading on: the gradient is added. Eq. 2 is computed in the same pass as eq. 1 (the
    // density counter counts that pass), but the density file on disk is not rewritten.
    const fs::path densityFile = [&] {
        for (const auto& e : fs::recursive_directory_iterator(cache))
            if (e.path().filename().string().find(".density.vdb") != std::string::npos)
                return e.path();
        return fs::path();
    }();
    ASSERT_FALSE(densityFile.empty());
    const auto before = fs::last_write_time(densityFile);
    s.shading = render::Shading::Phong;
    EXPECT_EQ(f.bake(s, cache), (Counts{1, 1, 0, 0, 0}));
    EXPECT_EQ(fs::last_write_time(densityFile), before);
    // Both on disk now: Gooch or silhouettes need nothing new.
    s.shading = render::Shading::Gooch, s.silhouettes = true;
    EXPECT_EQ(f.bake(s, cache), (Counts{0, 0, 0, 0, 0}));
}
