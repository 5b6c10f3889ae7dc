// SPDX-License-Identifier: MIT
// plume render in the particle modes (issue 8), end to end: spheres and points pictures with no
// density baked or stored, the scene keys through --scene and --save-scene, and clear errors.
#include <gtest/gtest.h>

#include <fstream>

#include "CliRun.h"
#include "plume/render/Image.h"
#include "plume/render/Scene.h"

using plume::test::coverage;
using plume::test::runPlume;
using plume::test::scratch;

namespace {

const std::string& particleDemo() {
    static const std::string path = [] {
        const auto dir = scratch() / "particles-demo";
        const auto r =
            runPlume("demo karman --particles 3000 --steps 2 --quiet --out " + dir.string());
        EXPECT_EQ(r.rc, 0) << r.err;
        return (dir / "karman.h5part").string();
    }();
    return path;
}

}  // namespace

TEST(ParticlesCli, SpheresAndPointsBakeNoDensity) {
    const auto cache = scratch() / "particles-cache";
    for (const char* mode : {"spheres", "points"}) {
        const auto png = scratch() / (std::string(mode) + ".png");
        const auto r = runPlume("render " + particleDemo() + " --step 1 --mode " + mode +
                                " --colour-by speed --depth-silhouettes --size 160x120 -o " +
                                png.string() + " --cache " + cache.string());
        ASSERT_EQ(r.rc, 0) << r.out << r.err;
        EXPECT_NE(r.out.find("density  not baked"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("3000 particles"), std::string::npos) << r.out;
        EXPECT_GT(coverage(png), 0.02) << mode;
    }
    EXPECT_EQ(plume::test::countFiles(cache, ".density.vdb") +
                  plume::test::countFiles(cache, ".bricks-u16.bin"),
              0u)
        << "no density baked or stored";
}

TEST(ParticlesCli, SceneKeysRoundTripThroughTheCommand) {
    const auto saved = scratch() / "particles-scene.json";
    const auto png = scratch() / "ellipsoid-free.png";
    auto r = runPlume("render " + particleDemo() +
                      " --mode spheres --colour-by velocity[0] --colour-range -1,1 "
                      "--sphere-radius 0.02 --particle-shading gooch --depth-threshold 0.3 --size "
                      "96x64 --save-scene " +
                      saved.string() + " -o " + png.string() + " --cache " +
                      (scratch() / "particles-cache-2").string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    const plume::render::Scene s = plume::render::loadScene(saved);
    EXPECT_EQ(s.mode, plume::render::RenderMode::Spheres);
    EXPECT_EQ(s.particles.colourAttribute, "velocity[0]");
    EXPECT_DOUBLE_EQ((*s.particles.colourRange)[0], -1.0);
    EXPECT_DOUBLE_EQ(s.particles.radius, 0.02);
    EXPECT_EQ(s.particles.shading, plume::render::Shading::Gooch);
    EXPECT_DOUBLE_EQ(s.depthSilhouettes.threshold, 0.3);
    r = runPlume("render " + particleDemo() + " --scene " + saved.string() + " --size 96x64 -o " +
                 png.string() + " --cache " + (scratch() / "particles-cache-2").string());
    EXPECT_EQ(r.rc, 0) << r.err;
}

TEST(ParticlesCli, BadAttributesAndValuesAreClearErrors) {
    const auto png = scratch() / "bad.png";
    const std::string base = "render " + particleDemo() + " --size 64x48 -o " + png.string() +
                             " --cache " + (scratch() / "particles-cache-3").string() + " ";
    for (const auto& [flags, needle] : std::vector<std::pair<std::string, std::string>>{
             {"--mode spheres --colour-by nosuch", "nosuch"},
             {"--mode spheres --colour-by velocity[7]", "3 components"},
             {"--mode spheres --tensor speed", "6 or 9"},
             {"--mode cubes", "unknown mode"},
             {"--mode points --colour-range 2,1", "--colour-range"},
             {"--mode spheres --sphere-radius -1", "--sphere-radius"}}) {
        const auto r = runPlume(base + flags);
        EXPECT_NE(r.rc, 0) << flags;
        EXPECT_NE((r.out + r.err).find(needle), std::string::npos) << flags << ": " << r.err;
    }
}
