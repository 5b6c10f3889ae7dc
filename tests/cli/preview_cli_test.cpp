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
