// SPDX-License-Identifier: MIT
// plume render end to end: a PNG that shows the volume, the gradient only when the scene needs
// it, a range with one normalisation, and clear errors.
#include <gtest/gtest.h>

#include "CliRun.h"
#include "plume/render/Image.h"
#include "plume/render/Scene.h"

using plume::test::coverage;
using plume::test::runPlume;
using plume::test::scratch;

namespace {

const std::string& smallDemo() {
    static const std::string path = [] {
        const auto dir = scratch() / "render-demo";
        const auto r = runPlume("demo karman --particles 4000 --steps 3 --quiet --out " + dir.string());
        EXPECT_EQ(r.rc, 0) << r.err;
        return (dir / "karman.h5part").string();
    }();
    return path;
}


}  // namespace

TEST(RenderCli, WritesAPictureAndBakesNoGradientUnlessTheSceneNeedsIt) {
    const auto cache = scratch() / "render-cache-1";
    const auto png = scratch() / "plain.png";
    auto r = runPlume("render " + smallDemo() + " --step 1 --shading none --size 160x120 -o " + png.string() +
                      " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_GT(coverage(png), 0.02);  // the vortex street, not an empty picture
    EXPECT_NE(r.out.find("no gradient (not needed)"), std::string::npos) << r.out;
    EXPECT_EQ(plume::test::countFiles(cache, ".gradient.vdb"), 0u);
    EXPECT_EQ(plume::test::countFiles(cache, ".density.vdb"), 1u);

    r = runPlume("render " + smallDemo() + " --step 1 --shading gooch --size 160x120 -o " + png.string() +
                 " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("gradient baked"), std::string::npos) << r.out;
    EXPECT_EQ(plume::test::countFiles(cache, ".gradient.vdb"), 1u);
    EXPECT_EQ(plume::test::countFiles(cache, ".density.vdb"), 1u);  // the density was not baked again
}

TEST(RenderCli, ARangeWritesOnePngPerStepWithOneNormalisation) {
    const auto cache = scratch() / "render-cache-2";
    const auto dir = scratch() / "frames";
    const auto scene = scratch() / "saved-scene.json";
    const auto r = runPlume("render " + smallDemo() + " --steps 0:2 --size 96x64 --silhouettes --save-scene " +
                            scene.string() + " -o " + dir.string() + " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_EQ(plume::test::countFiles(dir, ".png"), 3u);
    EXPECT_NE(r.out.find("max over all steps"), std::string::npos) << r.out;  // all 3 steps were baked
    const auto again = runPlume("render " + smallDemo() + " --scene " + scene.string() + " --size 96x64 -o " +
                                (scratch() / "again.png").string() + " --cache " + cache.string());
    ASSERT_EQ(again.rc, 0) << again.err;
    EXPECT_NE(again.out.find("silhouettes on"), std::string::npos) << again.out;
}

// Issue 20's knobs reach the scene: what --save-scene writes is what the flags asked for.
TEST(RenderCli, VolumeQualityFlagsReachTheScene) {
    const auto scene = scratch() / "quality-scene.json";
    const auto png = scratch() / "quality.png";
    const auto r = runPlume("render " + smallDemo() + " --step 1 --size 96x64 --no-preintegration --jitter "
                            "--silhouette-refine 2 --skip-opacity 0.01 --moving --save-scene " + scene.string() +
                            " -o " + png.string() + " --cache " + (scratch() / "render-cache-4").string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_GT(coverage(png), 0.02);
    const plume::render::Scene s = plume::render::loadScene(scene);
    EXPECT_FALSE(s.preintegration);
    EXPECT_TRUE(s.jitter);
    EXPECT_EQ(s.silhouetteRefine, 2);
    EXPECT_EQ(s.skipOpacity, 0.01);
    EXPECT_EQ(s.rayStep, 2.0);  // --moving: the viewer's step while the camera moves
}

TEST(RenderCli, BadArgumentsAreClearErrors) {
    const auto out = (scratch() / "x.png").string();
    struct Case {
        std::string args, says;
        int rc;  // 1: a value that does not fit; 2: a malformed command line (docs/CLI.md)
    };
    for (const Case& c : std::vector<Case>{
             {"--size 0x10", "--size", 2},
             {"--size 100", "--size", 2},
             {"--shading toon", "unknown shading", 2},
             {"--colour-map jet", "unknown colour map", 2},
             {"--emphasis 0.5,0.2,0.1,0.1", "rhoMin exceeds rhoMax", 1},
             {"--emphasis 1,2", "--emphasis", 2},
             {"--ray-step 0", "--ray-step", 1},
             {"--silhouette-refine 0", "--silhouette-refine", 1},
             {"--skip-opacity 2", "--skip-opacity", 1},
             {"--step 99", "outside the sequence", 1},
             {"--scene /nonexistent.json", "/nonexistent.json", 1}}) {
        SCOPED_TRACE(c.args);
        const auto r = runPlume("render " + smallDemo() + " " + c.args + " -o " + out + " --cache " +
                                (scratch() / "render-cache-3").string());
        EXPECT_EQ(r.rc, c.rc);
        EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    }
    const auto r = runPlume("render -o " + out);
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("--demo"), std::string::npos) << r.err;
}

TEST(ViewCli, OpensUnderXvfbPlaysAndTakesAScreenshot) {
    const auto png = scratch() / "view.png";
    const auto cache = scratch() / "view-cache";
    const std::string cmd = "xvfb-run -a -s '-screen 0 1024x768x24' " + std::string(PLUME_BINARY) + " view " +
                            smallDemo() + " --play --fps 30 --frames 60 --screenshot " + png.string() +
                            " --cache " + cache.string() + " >" + (scratch() / "view.out").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << plume::test::slurp(scratch() / "view.out");
    EXPECT_GT(coverage(png), 0.01);
    EXPECT_GE(plume::test::countFiles(cache, ".density.vdb"), 1u);  // steps came through the streaming cache
}

TEST(ViewCli, WithoutADisplayItPointsToRender) {
    const std::string cmd = "env -u DISPLAY " + std::string(PLUME_BINARY) + " view " + smallDemo() +
                            " --frames 1 --cache " + (scratch() / "view-cache-2").string() + " >" +
                            (scratch() / "view2.out").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
    const std::string out = plume::test::slurp(scratch() / "view2.out");
    EXPECT_NE(out.find("no display"), std::string::npos) << out;
    EXPECT_NE(out.find("plume render"), std::string::npos) << out;
}
