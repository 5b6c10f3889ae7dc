// SPDX-License-Identifier: MIT
// Issue 20: the viewer shows an unchanged still picture again instead of drawing it; what makes
// a picture "unchanged" (the scene as drawn, the request, the renderer's and the arrows'
// revisions) and what forces a redraw.
#include <gtest/gtest.h>

#include "RenderTestSupport.h"
#include "ViewerDraw.h"
#include "plume/kernels/Kde.h"
#include "plume/render/FrameRenderer.h"
#include "plume/render/Headless.h"

using namespace plume;
using namespace plume::render;

namespace {

const bool kPinnedToLlvmpipe = test::pinLlvmpipe();

DrawRequest request() {
    DrawRequest r;
    r.width = 640, r.height = 400, r.hasStep = true, r.densityReference = 2.5;
    return r;
}

}  // namespace

TEST(PictureMemo, AnUnchangedStillPictureIsShownAgain) {
    const Scene s;
    PictureMemo memo;
    EXPECT_TRUE(memo.mustDraw(pictureKey(s, request(), 7)));
    EXPECT_FALSE(memo.mustDraw(pictureKey(s, request(), 7)));
    EXPECT_FALSE(memo.mustDraw(pictureKey(s, request(), 7)));
    EXPECT_EQ(memo.drawn(), 1u);
    EXPECT_EQ(memo.reused(), 2u);
    // The camera, the scene, the data (revision), the size or the normalisation: drawn again.
    Scene turned = s;
    turned.camera.azimuthDeg += 0.5;
    EXPECT_TRUE(memo.mustDraw(pictureKey(turned, request(), 7)));
    EXPECT_TRUE(memo.mustDraw(pictureKey(s, request(), 7)));
    EXPECT_TRUE(memo.mustDraw(pictureKey(s, request(), 8)));
    Scene gooch = s;
    gooch.shading = Shading::Gooch;
    EXPECT_TRUE(memo.mustDraw(pictureKey(gooch, request(), 8)));
    DrawRequest half = request();
    half.renderScale = 0.5f;
    EXPECT_TRUE(memo.mustDraw(pictureKey(gooch, half, 8)));
    DrawRequest other = half;
    other.densityReference = 3;
    EXPECT_TRUE(memo.mustDraw(pictureKey(gooch, other, 8)));
    EXPECT_FALSE(memo.mustDraw(pictureKey(gooch, other, 8)));
    memo.forget();  // a screenshot drew into the renderer's frame
    EXPECT_TRUE(memo.mustDraw(pictureKey(gooch, other, 8)));
    // The side-by-side comparison (two draws) and no step are never shown again.
    DrawRequest compare = request();
    compare.compare = true;
    EXPECT_EQ(pictureKey(s, compare, 1), "");
    EXPECT_TRUE(memo.mustDraw(""));
    EXPECT_TRUE(memo.mustDraw(""));
    DrawRequest none = request();
    none.hasStep = false;
    EXPECT_EQ(pictureKey(s, none, 1), "");
}

TEST(PictureMemo, TheRendererCountsWhatChangesItsFrames) {
    static HeadlessRenderer gpu;
    FrameRenderer& r = gpu.frame();
    const std::uint64_t r0 = r.revision();
    cache::BakedStep step;
    const std::vector<float> one{0.0f, 0.0f, 0.0f};
    step.blocks = kernels::bakeBinned(one, {0.1, 0.025, false});
    step.frame = {{0, 0, 0}, 0.025};
    step.meta.maxDensity = step.blocks.maxDensity;
    r.upload(step);
    const std::uint64_t r1 = r.revision();
    EXPECT_GT(r1, r0);
    r.setHighlight({});
    EXPECT_GT(r.revision(), r1);
    const std::uint64_t r2 = r.revision();
    r.draw(Scene{}, 32, 24, step.meta.maxDensity);  // drawing changes nothing it depends on
    EXPECT_EQ(r.revision(), r2);
}
