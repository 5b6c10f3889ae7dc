// SPDX-License-Identifier: MIT
// plume render --preview (issue 16): the preview picture only when asked, said on stderr and in
// the step lines, cached as its own entry (no exact entry made); without the flag no preview is
// ever written; a scene the preview cannot draw is refused.
#include <gtest/gtest.h>

#include "CliRun.h"

using plume::test::countFiles;
using plume::test::coverage;
using plume::test::runPlume;
using plume::test::scratch;

namespace {

const std::string& previewDemo() {
    static const std::string path = [] {
        const auto dir = scratch() / "preview-demo";
        const auto r =
            runPlume("demo karman --particles 20000 --steps 2 --quiet --out " + dir.string());
        EXPECT_EQ(r.rc, 0) << r.err;
        return (dir / "karman.h5part").string();
    }();
    return path;
}

}  // namespace

TEST(PreviewCli, RenderPreviewSaysItIsAPreviewAndBakesNothingExact) {
    const auto cache = scratch() / "preview-cache-1";
    const auto png = scratch() / "preview.png";
    auto r = runPlume("render " + previewDemo() + " --preview --preview-stride 8 --size 160x120 " +
                      "-o " + png.string() + " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_NE(r.err.find("note: step 0: a preview, not the exact bake: every 8th row"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.out.find("PREVIEW pictures, not the exact bake"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("step 0: PREVIEW"), std::string::npos) << r.out;
    EXPECT_GT(coverage(png), 0.02);  // the street, not an empty picture
    EXPECT_EQ(countFiles(cache, ".preview-s8-v2.bin"), 1u);
    EXPECT_EQ(countFiles(cache, ".bricks-u16.bin"), 0u);  // the exact bake is left undone

    // Asked again: from the disk cache.
    r = runPlume("render " + previewDemo() + " --preview --preview-stride 8 --size 160x120 -o " +
                 png.string() + " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.err.find("from the disk cache"), std::string::npos) << r.err;
    EXPECT_EQ(countFiles(cache, ".preview-s8-v2.bin"), 1u);
}

TEST(PreviewCli, RenderWithoutTheFlagNeverWritesAPreview) {
    const auto cache = scratch() / "preview-cache-2";
    const auto png = scratch() / "exact.png";
    const auto r = runPlume("render " + previewDemo() + " --size 160x120 -o " + png.string() +
                            " --cache " + cache.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    EXPECT_EQ(r.err.find("preview"), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("PREVIEW"), std::string::npos) << r.out;
    EXPECT_EQ(countFiles(cache, ".bin") - countFiles(cache, ".bricks-u16.bin"), 0u);
    EXPECT_EQ(countFiles(cache, ".bricks-u16.bin"), 1u);
}

TEST(PreviewCli, RefusesWhatAPreviewCannotDraw) {
    const auto png = scratch() / "refused.png";
    auto r = runPlume("render " + previewDemo() + " --preview --mode spheres --size 64x48 -o " +
                      png.string() + " --cache " + (scratch() / "preview-cache-3").string());
    EXPECT_EQ(r.rc, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("--preview previews the density of volume mode alone"), std::string::npos)
        << r.err;
    r = runPlume("render " + previewDemo() + " --preview --preview-stride 5000 --size 64x48 -o " +
                 png.string() + " --cache " + (scratch() / "preview-cache-3").string());
    EXPECT_EQ(r.rc, 2) << r.err;
    EXPECT_NE(r.err.find("stride 5000 is outside"), std::string::npos) << r.err;
}

// The viewer (under xvfb-run): an unbaked step's preview is drawn first, then the exact step;
// the harness says when. Without previews nothing but the exact step is drawn or stored.
TEST(PreviewCli, ViewDrawsThePreviewFirstThenTheExactStep) {
    const auto cache = scratch() / "preview-cache-view";
    auto view = [&](const std::string& flags) {
        const std::string cmd = "xvfb-run -a -s '-screen 0 1024x768x24' " +
                                std::string(PLUME_BINARY) + " view " + previewDemo() +
                                " --steps 1:1 --first-picture-times --cache " + cache.string() +
                                " " + flags + " >" + (scratch() / "view.out").string() + " 2>" +
                                (scratch() / "view.err").string();
        const int status = std::system(cmd.c_str());
        return plume::test::Result{WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                                   plume::test::slurp(scratch() / "view.out"),
                                   plume::test::slurp(scratch() / "view.err")};
    };
    auto r = view("");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    const auto preview = r.out.find("first picture: preview drawn at");
    const auto exact = r.out.find("first picture: exact step drawn at");
    ASSERT_NE(preview, std::string::npos) << r.out;
    ASSERT_NE(exact, std::string::npos) << r.out;
    EXPECT_LT(preview, exact) << r.out;
    EXPECT_EQ(countFiles(cache, ".preview-s1-v2.bin"), 1u);  // 20,000 rows: sampled whole
    EXPECT_EQ(countFiles(cache, ".bricks-u16.bin"), 1u);

    // Baked now: no preview is needed, none is drawn.
    r = view("");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.out.find("preview drawn"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("exact step drawn"), std::string::npos) << r.out;

    // --no-preview on an unbaked step: the exact step alone.
    std::filesystem::remove_all(cache);
    r = view("--no-preview");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.out.find("preview drawn"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("exact step drawn"), std::string::npos) << r.out;
    EXPECT_EQ(countFiles(cache, ".preview-"), 0u);
}
