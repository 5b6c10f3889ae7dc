// SPDX-License-Identifier: MIT
// Issue 19: the camera frames a box tightly (not its bounding sphere), the same in every mode;
// axis views, zoom and pinning; the overlays (triad, time label, outline) and the legend's
// ticks; the percentile colour range; the scene keys that came with them.
#include <gtest/gtest.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "RenderTestSupport.h"
#include "plume/Error.h"
#include "plume/demo/Demo.h"
#include "plume/kernels/Kde.h"
#include "plume/render/FrameRenderer.h"
#include "plume/render/Framing.h"
#include "plume/render/Headless.h"
#include "plume/render/Overlays.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
using namespace plume::render;

namespace {

const bool kPinnedToLlvmpipe = test::pinLlvmpipe();

/// The largest |x| and |y| of the box's corners in normalised device coordinates.
double ndcReach(const ViewSetup& v, const Box& b) {
    glm::dmat4 m;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m[c][r] = v.viewProj[4 * c + r];
    double reach = 0;
    for (int i = 0; i < 8; ++i) {
        const glm::dvec4 p = m * glm::dvec4(i & 1 ? b.hi[0] : b.lo[0], i & 2 ? b.hi[1] : b.lo[1],
                                            i & 4 ? b.hi[2] : b.lo[2], 1);
        EXPECT_GT(p.w, 0) << "a corner behind the eye";
        reach = std::max({reach, std::abs(p.x / p.w), std::abs(p.y / p.w)});
    }
    return reach;
}

bool sameView(const ViewSetup& a, const ViewSetup& b) {
    for (int i = 0; i < 16; ++i)
        if (std::abs(a.viewProj[i] - b.viewProj[i]) > 1e-5f * (1.0f + std::abs(a.viewProj[i])))
            return false;
    return std::abs(a.nearPlane - b.nearPlane) <= 1e-9 * a.farPlane &&
           std::abs(a.farPlane - b.farPlane) <= 1e-9 * a.farPlane;
}

}  // namespace

TEST(Framing, ViewDirectionsLookAlongTheirAxis) {
    Camera c;
    const struct {
        const char* name;
        std::array<double, 3> back;  // towards the eye: minus the direction of view
    } cases[] = {{"+x", {-1, 0, 0}}, {"-x", {1, 0, 0}},  {"+y", {0, -1, 0}},
                 {"-y", {0, 1, 0}},  {"+z", {0, 0, -1}}, {"-z", {0, 0, 1}}};
    for (const auto& k : cases) {
        applyViewDirection(c, parseViewDirection(k.name));
        const CameraBasis b = cameraBasis(c);
        for (int a = 0; a < 3; ++a)
            EXPECT_NEAR(b.back[std::size_t(a)], k.back[std::size_t(a)], 2e-3) << k.name;
        EXPECT_EQ(viewDirectionName(parseViewDirection(k.name)), std::string(k.name));
    }
    applyViewDirection(c,
                       ViewDirection::MinusZ);  // from above: +y up on the screen, +x to the right
    EXPECT_NEAR(cameraBasis(c).up[1], 1.0, 1e-3);
    EXPECT_NEAR(cameraBasis(c).right[0], 1.0, 1e-3);
    EXPECT_THROW(parseViewDirection("top"), plume::UsageError);
}

TEST(Framing, ABoxFillsThePictureWhereItsBoundingSphereDidNot) {
    // A flat, long box (the Karman street) seen from above.
    const Box street{{0, 0, 0}, {10, 2, 0.5}};
    const double lo[3] = {0, 0, 0}, hi[3] = {10, 2, 0.5}, origin[3] = {0, 0, 0};
    Scene s;
    applyViewDirection(s.camera, ViewDirection::MinusZ);
    const double sphere = ndcReach(viewFor(s, lo, hi, origin, 4.0 / 3.0), street);
    s.camera.frame = street;
    const double tight = ndcReach(viewFor(s, lo, hi, origin, 4.0 / 3.0), street);
    EXPECT_LT(sphere, 0.85);  // the sphere wastes the picture
    EXPECT_LE(tight, 1.0);    // every corner inside
    EXPECT_GT(tight, 0.94);   // and one at the 4 % margin
    // From an oblique view too.
    s.camera.azimuthDeg = 30, s.camera.elevationDeg = 20;
    const double oblique = ndcReach(viewFor(s, lo, hi, origin, 4.0 / 3.0), street);
    EXPECT_LE(oblique, 1.0);
    EXPECT_GT(oblique, 0.94);
}

TEST(Framing, TheFrameIsTheSameWhateverIsDrawnAndZoomAndPinningKeepIt) {
    Scene s;
    s.camera.frame = Box{{-1, -2, -3}, {4, 5, 6}};
    const double origin[3] = {0.5, 0.5, 0.5};
    // The volume's box and the particles' box differ: one frame, one camera.
    const double volLo[3] = {-2, -3, -4}, volHi[3] = {5, 6, 7}, parLo[3] = {-1.5, -2.5, -3.5},
                 parHi[3] = {4.5, 5.5, 6.5};
    const ViewSetup a = viewFor(s, volLo, volHi, origin, 1.5),
                    b = viewFor(s, parLo, parHi, origin, 1.5);
    EXPECT_TRUE(std::equal(a.view, a.view + 16, b.view));
    EXPECT_EQ(a.eye[0], b.eye[0]);
    // Zoom 2 halves the fitted distance; pinning fixes what is shown.
    const double d1 = placeCamera(s.camera, volLo, volHi, origin, 1.5).distance;
    Scene z = s;
    z.camera.zoom = 2;
    EXPECT_NEAR(placeCamera(z.camera, volLo, volHi, origin, 1.5).distance, 0.5 * d1, 1e-12 * d1);
    Scene pinned = s;
    pinCamera(pinned.camera, volLo, volHi, origin, 1.5);
    ASSERT_TRUE(pinned.camera.target && pinned.camera.distance > 0);
    EXPECT_TRUE(sameView(viewFor(pinned, volLo, volHi, origin, 1.5), a));
    resetCamera(pinned.camera);
    EXPECT_FALSE(pinned.camera.target);
    EXPECT_EQ(pinned.camera.distance, 0);
}

TEST(Legend, TicksAreRoundNumbersInTheRange) {
    EXPECT_EQ(legendTicks(0, 1, 5), (std::vector<double>{0, 0.25, 0.5, 0.75, 1}));
    const auto t = legendTicks(0.0793, 4.578, 5);
    ASSERT_FALSE(t.empty());
    EXPECT_GE(t.front(), 0.0793);
    EXPECT_LE(t.back(), 4.578);
    EXPECT_EQ(t, (std::vector<double>{2, 4}));
}

TEST(ColourRange, PercentilesIgnoreOneOutlier) {
    std::vector<float> v;
    for (int i = 0; i < 1000; ++i) v.push_back(float(i) / 999.0f);
    v.push_back(1e6f);
    v.push_back(std::numeric_limits<float>::quiet_NaN());
    const auto r = colourPercentiles(v, {0, 1e6f});
    EXPECT_NEAR(r[0], 0.01, 0.003);
    EXPECT_NEAR(r[1], 0.99, 0.003);
    EXPECT_EQ(colourPercentiles(std::vector<float>(50, 2.0f), {2, 2}),
              (std::array<float, 2>{2, 2}));
}

TEST(Scenes, OverlaysStepZoomAndAutoRangeRoundTrip) {
    Scene s;
    s.overlays = {true, true, true};
    s.step = 17;
    s.camera.zoom = 2.5;
    s.particles.autoRange = AutoRange::MinMax;
    s.camera.frame = Box{{0, 0, 0}, {1, 1, 1}};  // from the data: not stored
    const Scene back = sceneFromJson(sceneToJson(s));
    EXPECT_EQ(back.overlays, s.overlays);
    EXPECT_EQ(back.step, std::optional<std::size_t>(17));
    EXPECT_EQ(back.camera.zoom, 2.5);
    EXPECT_EQ(back.particles.autoRange, AutoRange::MinMax);
    EXPECT_FALSE(back.camera.frame);
    EXPECT_THROW(sceneFromJson(R"({"step": 1.5})"), plume::Error);
    EXPECT_THROW(sceneFromJson(R"({"overlays": {"grid": true}})"), plume::Error);
    EXPECT_THROW(sceneFromJson(R"({"particles": {"autoRange": "median"}})"), plume::Error);
}

namespace {

/// A small Karman step and the box of its particles.
struct KarmanStep {
    cache::BakedStep step;
    Box box;
};

const KarmanStep& karman() {
    static const KarmanStep k = [] {
        std::vector<float> xyz;
        demo::DemoOptions o;
        o.particles = 6000, o.steps = 12, o.seed = 1;
        const auto seed = demo::generate(
            "karman", o, [&](const demo::Frame& f) { xyz.assign(f.xyz.begin(), f.xyz.end()); });
        const double r = kernels::kernelRadius(seed.volume, xyz.size() / 3, 12.0);
        KarmanStep out;
        out.step.blocks = kernels::bakeBinned(xyz, {r, r / 4, true});
        out.step.frame = {{0, 0, 0}, r / 4};
        out.step.hasGradient = true;
        out.step.meta.maxDensity = out.step.blocks.maxDensity;
        out.step.meta.time = 5.5, out.step.meta.step = 11;
        out.box = {{1e30, 1e30, 1e30}, {-1e30, -1e30, -1e30}};
        for (std::size_t i = 0; i < xyz.size(); ++i)
            out.box.lo[i % 3] = std::min(out.box.lo[i % 3], double(xyz[i])),
                           out.box.hi[i % 3] = std::max(out.box.hi[i % 3], double(xyz[i]));
        out.box = padded(out.box, 0.5 * r);
        return out;
    }();
    return k;
}

Image renderWithOverlays(const Scene& s, int w, int h) {
    static HeadlessRenderer gpu;
    FrameRenderer& fr = gpu.frame();
    fr.upload(karman().step);
    Image img = fr.render(s, w, h, karman().step.meta.maxDensity);
    double lo[3], hi[3], origin[3];
    fr.bounds(s, lo, hi, origin);
    const int scale = overlayScale(w, h);
    drawOverlays(img,
                 overlayGeometry(s, fr.view(s, double(w) / h), lo, hi, origin, w, h,
                                 timeLabel(5.5, 11, 0, 11), scale),
                 scale);
    return img;
}

}  // namespace

// Reference images (tests/baselines, metric in RenderTestSupport.h): the street framed from above
// by its box; the triad, the time label and the outline over an oblique view.
TEST(FramingBaselines, KarmanFromAboveFillsThePicture) {
    Scene s;
    s.shading = Shading::None;
    s.camera.frame = karman().box;
    applyViewDirection(s.camera, ViewDirection::MinusZ);
    test::expectBaseline("framing_karman_top", renderWithOverlays(s, 240, 160));
}

TEST(FramingBaselines, TriadTimeLabelAndOutline) {
    Scene s;
    s.shading = Shading::None;
    s.camera.frame = karman().box;
    s.camera.elevationDeg = 35;
    s.overlays = {true, true, true};
    const Image img = renderWithOverlays(s, 320, 240);
    test::expectBaseline("overlays_triad_time_outline", img);
    // The triad's x axis is red, its y green, its z blue, in the bottom-left corner.
    std::size_t red = 0, green = 0, blue = 0;
    for (int y = img.height / 2; y < img.height; ++y)
        for (int x = 0; x < img.width / 3; ++x) {
            const std::uint8_t* p =
                &img.rgba[(std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 4];
            red += p[0] == 220 && p[1] == 50, green += p[0] == 40 && p[1] == 160,
                blue += p[0] == 38 && p[2] == 220;
        }
    EXPECT_GT(red, 10u);
    EXPECT_GT(green, 10u);
    EXPECT_GT(blue, 10u);
}
