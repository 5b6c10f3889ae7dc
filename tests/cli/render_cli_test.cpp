// SPDX-License-Identifier: MIT
// plume render end to end: a PNG that shows the volume, the gradient only when the scene needs
// it, a range with one normalisation, and clear errors.
#include <gtest/gtest.h>

#include <random>

#include "CliRun.h"
#include "TestFiles.h"
#include "plume/render/Image.h"
#include "plume/render/Scene.h"

using plume::test::coverage;
using plume::test::runPlume;
using plume::test::scratch;

namespace {

const std::string& smallDemo() {
    static const std::string path = [] {
        const auto dir = scratch() / "render-demo";
        const auto r =
            runPlume("demo karman --particles 4000 --steps 3 --quiet --out " + dir.string());
        EXPECT_EQ(r.rc, 0) << r.err;
        return (dir / "karman.h5part").string();
    }();
    return path;
}

}  // namespace

TEST(RenderCli, WritesAPictureAndBakesNoGradientUnlessTheSceneNeedsIt) {
    const auto cache = scratch() / "render-cache-1";
    const auto png = scratch() / "plain.png";
    auto r = runPlume("render " + smallDemo() + " --step 1 --shading none --size 160x120 -o " +
                      png.string() + " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_GT(coverage(png), 0.02);  // the vortex street, not an empty picture
    EXPECT_NE(r.out.find("no gradient (not needed)"), std::string::npos) << r.out;
    EXPECT_EQ(plume::test::countFiles(cache, ".bricks-u16.bin"), 1u);  // the default, compact form
    EXPECT_EQ(plume::test::countFiles(cache, ".vdb"), 0u);

    // Shaded bricks: central differences of the same entry, nothing baked or written again.
    const auto before =
        std::filesystem::last_write_time(*plume::test::firstFile(cache, ".bricks-u16.bin"));
    r = runPlume("render " + smallDemo() + " --step 1 --shading gooch --size 160x120 -o " +
                 png.string() + " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("gradient from central differences"), std::string::npos) << r.out;
    EXPECT_EQ(plume::test::countFiles(cache, ".bricks-u16.bin"), 1u);
    EXPECT_EQ(std::filesystem::last_write_time(*plume::test::firstFile(cache, ".bricks-u16.bin")),
              before);
    EXPECT_EQ(plume::test::countFiles(cache, ".vdb"), 0u);

    // The vdb form bakes the gradient only when the scene shades.
    r = runPlume("render " + smallDemo() +
                 " --step 1 --shading none --volume-format vdb --size 160x120 -o " + png.string() +
                 " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(plume::test::countFiles(cache, ".gradient.vdb"), 0u);
    EXPECT_EQ(plume::test::countFiles(cache, ".density.vdb"), 1u);
    r = runPlume("render " + smallDemo() +
                 " --step 1 --shading gooch --volume-format vdb --size 160x120 -o " + png.string() +
                 " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("gradient baked"), std::string::npos) << r.out;
    EXPECT_EQ(plume::test::countFiles(cache, ".gradient.vdb"), 1u);
    EXPECT_EQ(plume::test::countFiles(cache, ".density.vdb"),
              1u);  // the density was not baked again
}

TEST(RenderCli, CompactBricksDrawTheFloatPathsPicture) {
    // The u16 bricks (central differences) against the vdb form with its baked gradient: the
    // same picture within the compact form's measured error (docs/ACCURACY.md: >= 45 dB).
    const auto cache = scratch() / "render-cache-forms";
    const auto a = scratch() / "form-u16.png", b = scratch() / "form-vdb.png";
    for (const auto& [png, form] : {std::pair{a, "u16"}, {b, "vdb"}}) {
        const auto r = runPlume("render " + smallDemo() +
                                " --step 1 --shading phong --size 200x150 --volume-format " + form +
                                " -o " + png.string() + " --cache " + cache.string());
        ASSERT_EQ(r.rc, 0) << r.err;
    }
    const auto d = plume::render::compareImages(plume::render::readPng(a.string()),
                                                plume::render::readPng(b.string()), 8);
    EXPECT_GT(d.psnr, 40.0);
    EXPECT_LT(d.fractionOver, 0.01);
    EXPECT_GT(coverage(a), 0.02);
}

TEST(RenderCli, ARangeWritesOnePngPerStepWithOneNormalisation) {
    const auto cache = scratch() / "render-cache-2";
    const auto dir = scratch() / "frames";
    const auto scene = scratch() / "saved-scene.json";
    const auto r =
        runPlume("render " + smallDemo() + " --steps 0:2 --size 96x64 --silhouettes --save-scene " +
                 scene.string() + " -o " + dir.string() + " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_EQ(plume::test::countFiles(dir, ".png"), 3u);
    EXPECT_NE(r.out.find("max over all steps"), std::string::npos)
        << r.out;  // all 3 steps were baked
    const auto again =
        runPlume("render " + smallDemo() + " --scene " + scene.string() + " --size 96x64 -o " +
                 (scratch() / "again.png").string() + " --cache " + cache.string());
    ASSERT_EQ(again.rc, 0) << again.err;
    EXPECT_NE(again.out.find("silhouettes on"), std::string::npos) << again.out;
}

// Issue 20's knobs reach the scene: what --save-scene writes is what the flags asked for.
TEST(RenderCli, VolumeQualityFlagsReachTheScene) {
    const auto scene = scratch() / "quality-scene.json";
    const auto png = scratch() / "quality.png";
    const auto r = runPlume("render " + smallDemo() +
                            " --step 1 --size 96x64 --no-preintegration --jitter "
                            "--silhouette-refine 2 --skip-opacity 0.01 --moving --save-scene " +
                            scene.string() + " -o " + png.string() + " --cache " +
                            (scratch() / "render-cache-4").string());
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
    for (const Case& c :
         std::vector<Case>{{"--size 0x10", "--size", 2},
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
        const auto r = runPlume("render " + smallDemo() + " " + c.args + " -o " + out +
                                " --cache " + (scratch() / "render-cache-3").string());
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
    const std::string cmd = "xvfb-run -a -s '-screen 0 1024x768x24' " + std::string(PLUME_BINARY) +
                            " view " + smallDemo() + " --play --fps 30 --frames 60 --screenshot " +
                            png.string() + " --cache " + cache.string() + " >" +
                            (scratch() / "view.out").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
        << plume::test::slurp(scratch() / "view.out");
    EXPECT_GT(coverage(png), 0.01);
    EXPECT_GE(plume::test::countFiles(cache, ".bricks-u16.bin"),
              1u);  // steps came through the streaming cache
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

// Issue 19, item 4: with unbaked steps and one frame, the scripted screenshot waits for the step
// under the playhead instead of writing the background alone.
TEST(ViewCli, AScriptedScreenshotWaitsForItsStep) {
    const auto png = scratch() / "view-wait.png";
    const auto cache = scratch() / "view-cache-wait";  // fresh: nothing baked yet
    const std::string cmd = "xvfb-run -a -s '-screen 0 1280x800x24' " + std::string(PLUME_BINARY) +
                            " view " + smallDemo() + " --frames 1 --steps 2 --screenshot " +
                            png.string() + " --cache " + cache.string() + " >" +
                            (scratch() / "view-wait.out").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    const std::string out = plume::test::slurp(scratch() / "view-wait.out");
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
    EXPECT_GT(coverage(png), 0.01) << "an empty picture";
    EXPECT_NE(out.find("screenshot of step 2 written to " + png.string()), std::string::npos)
        << out;
}

// Issue 19: a range named like a PNG is refused (it used to become a folder of that name), and
// --step says --step.
TEST(RenderCli, ARangeIntoAPngNameAndAStepOutsideSayWhatIsWrong) {
    const auto png = scratch() / "range.png";
    auto r = runPlume("render " + smallDemo() + " --steps 0:1 -o " + png.string() + " --cache " +
                      (scratch() / "render-cache-range").string());
    EXPECT_EQ(r.rc, 2) << r.err;
    EXPECT_NE(r.err.find("names a PNG"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(png));
    r = runPlume("render " + smallDemo() + " --step 100 -o " + png.string() + " --cache " +
                 (scratch() / "render-cache-range").string());
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("--step '100' is outside the sequence (steps are 0..2)"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("--steps"), std::string::npos) << r.err;
}

// Issue 19: the camera flags reach the picture (a bad value is a usage error), the overlays are
// drawn, and --colour-by in volume mode says it is not supported.
TEST(RenderCli, CameraFlagsOverlaysAndTheVolumeColourWarning) {
    const auto cache = (scratch() / "render-cache-camera").string();
    const auto top = scratch() / "top.png", near = scratch() / "near.png";
    auto r =
        runPlume("render " + smallDemo() + " --view -z -o " + top.string() + " --cache " + cache);
    ASSERT_EQ(r.rc, 0) << r.err;
    r = runPlume("render " + smallDemo() + " --view -z --zoom 2 -o " + near.string() + " --cache " +
                 cache);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_GT(coverage(near),
              1.5 * coverage(top));  // twice as near: the data covers more of the picture
    r = runPlume("render " + smallDemo() + " --view sideways -o " + top.string() + " --cache " +
                 cache);
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("expected +x, -x, +y, -y, +z, -z or iso"), std::string::npos) << r.err;
    r = runPlume("render " + smallDemo() + " --target 1,2 -o " + top.string() + " --cache " +
                 cache);
    EXPECT_EQ(r.rc, 2);
    EXPECT_NE(r.err.find("--target '1,2': expected X,Y,Z"), std::string::npos) << r.err;
    r = runPlume("render " + smallDemo() + " --colour-by speed -o " + top.string() + " --cache " +
                 cache);
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.err.find("--colour-by speed is not supported in volume mode yet"),
              std::string::npos)
        << r.err;
    const auto plain = scratch() / "plain-overlays.png", marked = scratch() / "marked-overlays.png";
    ASSERT_EQ(runPlume("render " + smallDemo() + " -o " + plain.string() + " --cache " + cache).rc,
              0);
    ASSERT_EQ(runPlume("render " + smallDemo() + " --axes --time-label --outline -o " +
                       marked.string() + " --cache " + cache)
                  .rc,
              0);
    EXPECT_GT(coverage(marked), coverage(plain) + 0.002);
}

// Issue 19: a demo carries its view (Karman: from above) and its framing (over the range) in its
// file; flags override both.
TEST(RenderCli, ADemoOpensWithTheViewItsFileCarries) {
    const auto cache = (scratch() / "render-cache-demo-view").string();
    const auto byDefault = scratch() / "demo-default", fromAbove = scratch() / "demo-top",
               side = scratch() / "demo-side";
    ASSERT_EQ(runPlume("render " + smallDemo() + " --steps 0:2 -o " + byDefault.string() +
                       " --cache " + cache)
                  .rc,
              0);
    ASSERT_EQ(runPlume("render " + smallDemo() + " --steps 0:2 --view -z --frame range -o " +
                       fromAbove.string() + " --cache " + cache)
                  .rc,
              0);
    ASSERT_EQ(runPlume("render " + smallDemo() + " --steps 0:2 --view +y -o " + side.string() +
                       " --cache " + cache)
                  .rc,
              0);
    const plume::render::Image a = plume::render::readPng(byDefault / "step_000002.png"),
                               b = plume::render::readPng(fromAbove / "step_000002.png"),
                               c = plume::render::readPng(side / "step_000002.png");
    EXPECT_EQ(a.rgba, b.rgba);  // the file's PlumeView -z and PlumeFrame range
    EXPECT_NE(a.rgba, c.rgba);
}

// Issue 19, item 4: a step that cannot be shown is exit status 1 with the reason, and no picture.
TEST(ViewCli, AScriptedScreenshotOfAFailedStepSaysWhyAndWritesNothing) {
    plume::test::TempDir dir;
    const std::string path = dir.file("bad.h5part");
    {
        plume::test::H5Builder b(path);
        b.attribute("/", "SeedVolume", 1.0);
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int s = 0; s < 3; ++s) {
            if (s == 2) {  // x, y and z of different lengths
                b.group("/Step#2");
                b.floats("/Step#2/x", {0.1f, 0.2f, 0.3f})
                    .floats("/Step#2/y", {0.1f})
                    .floats("/Step#2/z", {0.5f});
                continue;
            }
            std::vector<double> xyz(3 * 400);
            for (double& v : xyz) v = u(rng);
            plume::test::addH5PartStep(b, "/Step#" + std::to_string(s), xyz, 0.1 * s);
        }
    }
    const auto png = scratch() / "view-failed.png";
    const std::string cmd = "xvfb-run -a -s '-screen 0 1280x800x24' " + std::string(PLUME_BINARY) +
                            " view " + path + " --frames 1 --steps 2 --screenshot " + png.string() +
                            " --cache " + dir.file("cache") + " >" +
                            (scratch() / "view-failed.out").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    const std::string out = plume::test::slurp(scratch() / "view-failed.out");
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << out;
    EXPECT_NE(out.find("step 2 failed"), std::string::npos) << out;
    EXPECT_NE(out.find("no screenshot written"), std::string::npos) << out;
    EXPECT_FALSE(std::filesystem::exists(png));
}

// Issue 19: a scene file holds the step; `plume render --scene` starts there, --step overrides.
TEST(RenderCli, TheSceneFilesStepIsTheDefaultStep) {
    const auto scene = scratch() / "with-step.json", png = scratch() / "scene-step.png";
    std::ofstream(scene) << R"({"step": 2, "overlays": {"timeLabel": true}})";
    const auto cache = (scratch() / "render-cache-scene-step").string();
    auto r = runPlume("render " + smallDemo() + " --scene " + scene.string() + " -o " +
                      png.string() + " --cache " + cache);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("steps 2..2"), std::string::npos) << r.out;
    r = runPlume("render " + smallDemo() + " --scene " + scene.string() + " --step 1 -o " +
                 png.string() + " --cache " + cache);
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("steps 1..1"), std::string::npos) << r.out;
}
