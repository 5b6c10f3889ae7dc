// SPDX-License-Identifier: MIT
// Trajectory arrows inside the volume (section 4.4): arrows drawn first into a GeometryLayer,
// the raycaster stopping each ray at their depth. A dense ball with one arrow in front of it,
// one inside it and one behind it: the front one shows in full, the inner one partly, the
// one behind is hidden (an overlay drawn over the picture fails this). The GPU composite is held
// to the CPU reference with the same layer, and to a baseline image.
#include <gtest/gtest.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <thread>

#include "RenderTestSupport.h"
#include "ViewerArrows.h"  // render/src: the viewer's arrows without a window

#include "plume/Error.h"
#include "plume/kernels/Kde.h"
#include "plume/render/ArrowRenderer.h"
#include "plume/render/GeometryLayer.h"
#include "plume/render/Headless.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
using namespace plume::render;

namespace {

const bool kPinnedToLlvmpipe = [] {  // as baseline_test.cpp: the baselines are llvmpipe's
    ::setenv("EGL_PLATFORM", "surfaceless", 0);
    ::setenv("GALLIUM_DRIVER", "llvmpipe", 0);
    ::setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);
    return true;
}();

constexpr int kW = 160, kH = 120;

const cache::BakedStep& denseBall() {
    static const cache::BakedStep step = [] {
        std::mt19937 rng(3);
        std::uniform_real_distribution<float> u(-0.3f, 0.3f);
        std::vector<float> xyz;
        while (xyz.size() < 3 * 20000) {
            const float x = u(rng), y = u(rng), z = u(rng);
            if (x * x + y * y + z * z < 0.09f) xyz.insert(xyz.end(), {x, y, z});
        }
        const double r = 0.08;
        cache::BakedStep s;
        s.blocks = kernels::bakeBinned(xyz, {r, r / 4, false});
        s.frame = {{0, 0, 0}, r / 4};
        s.meta.maxDensity = s.blocks.maxDensity;
        return s;
    }();
    return step;
}

// Three horizontal arrows (along +y, window 3) at depth x: in front (+0.45, z +0.12), inside
// (+0.15, half way to the centre, z 0) and behind (-0.45, z -0.12), seen from +x.
cache::TrajectoryArrows threeArrows() {
    cache::TrajectoryArrows a;
    a.window = 3;
    const float at[3][2] = {{0.45f, 0.12f}, {0.15f, 0.0f}, {-0.45f, -0.12f}};
    for (const auto& p : at) {
        for (float y : {-0.15f, 0.0f, 0.15f}) a.xyz.insert(a.xyz.end(), {p[0], y, p[1]});
        a.members.push_back(10);
    }
    return a;
}

Scene scene() {
    Scene s;
    s.shading = Shading::None;
    s.camera.azimuthDeg = 0, s.camera.elevationDeg = 0;
    s.camera.target = std::array<double, 3>{0, 0, 0};
    s.camera.distance = 1.6;
    s.emphasis = {0.0, 1.0, 0.22, 0.22};
    s.colourMap = "inferno";
    return s;
}

struct Fixture {
    HeadlessRenderer gpu;  // first: its context is the current one for the rest
    ArrowRenderer arrows;
    GeometryTarget target;
    ArrowStyle style;
    Fixture() {
        gpu.volume().upload(denseBall());
        arrows.upload(threeArrows());
        style.width = 0.05;
    }
};

Fixture& fixture() {
    static Fixture f;
    return f;
}

/// Pixel (image rows top to bottom) where world point p lands.
std::array<int, 2> pixelOf(const Scene& s, glm::dvec3 p) {
    double lo[3], hi[3], origin[3];
    fixture().gpu.volume().bounds(lo, hi, origin);
    const ViewSetup v = viewFor(s, lo, hi, origin, double(kW) / kH);
    glm::mat4 m;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m[c][r] = v.viewProj[4 * c + r];
    const glm::vec4 clip = m * glm::vec4(glm::vec3(p), 1.0f);
    const double nx = clip.x / clip.w, ny = clip.y / clip.w;
    return {int((nx + 1) * 0.5 * kW), kH - 1 - int((ny + 1) * 0.5 * kH)};
}

std::array<int, 3> rgb(const Image& img, std::array<int, 2> px) {
    const std::size_t i = 4 * (std::size_t(px[1]) * std::size_t(img.width) + std::size_t(px[0]));
    return {img.rgba[i], img.rgba[i + 1], img.rgba[i + 2]};
}

int maxDiff(std::array<int, 3> a, std::array<int, 3> b) {
    int d = 0;
    for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(a[std::size_t(k)] - b[std::size_t(k)]));
    return d;
}

}  // namespace

TEST(Arrows, FrontInsideAndBehindADenseRegion) {
    Fixture& f = fixture();
    const Scene s = scene();
    const double ref = denseBall().meta.maxDensity;
    const Image without = f.gpu.volume().render(s, kW, kH, ref);
    const GeometryLayer layer =
        drawArrowLayer(f.arrows, f.target, f.gpu.volume(), s, f.style, kW, kH);
    const Image with = f.gpu.volume().render(s, kW, kH, ref, &layer);
    writePng(with, std::filesystem::temp_directory_path() / "plume-arrows-ball.png");

    const std::array<int, 3> grey{158, 158, 158};  // 0.62 * 255
    const auto front = pixelOf(s, {0.45, 0.07, 0.12}), inside = pixelOf(s, {0.15, 0.07, 0}),
               behind = pixelOf(s, {-0.45, 0.07, -0.12});
    // In front: the arrow's own grey, whatever lies behind it.
    EXPECT_LE(maxDiff(rgb(with, front), grey), 2) << "front arrow";
    // Inside: seen through the ball's front part, neither hidden nor drawn over it.
    EXPECT_GE(maxDiff(rgb(with, inside), rgb(without, inside)), 12) << "inner arrow: hidden";
    EXPECT_GE(maxDiff(rgb(with, inside), grey), 40) << "inner arrow: drawn over the volume";
    // Behind the whole ball: hidden (an overlay would show grey here).
    EXPECT_LE(maxDiff(rgb(with, behind), rgb(without, behind)), 6) << "arrow behind the ball shows";
    EXPECT_GE(maxDiff(rgb(with, behind), grey), 40);

    // The CPU reference raycaster with the same layer, read back.
    const GeometryLayerPixels pixels = f.target.readBack();
    const Image cpu = renderReference(denseBall(), s, kW, kH, ref, &pixels);
    const ImageDifference d = compareImages(with, cpu, 3);
    EXPECT_LT(d.fractionOver, 0.01) << "max " << d.maxAbs << " psnr " << d.psnr;
    EXPECT_GT(d.psnr, 38.0);

    // A baseline, as tests/render/baseline_test.cpp (PSNR >= 35 dB, <= 1 % off by > 8).
    const auto base = plume::test::sourceDir() / "tests/baselines/arrows_dense_ball.png";
    if (!std::filesystem::exists(base)) {
        writePng(with, base);
        FAIL() << "no baseline " << base
               << ": wrote this run's picture there; look at it, then commit it";
    }
    const ImageDifference b = compareImages(with, readPng(base), 8);
    EXPECT_GE(b.psnr, 35.0);
    EXPECT_LE(b.fractionOver, 0.01);
}

TEST(Arrows, AnEmptyLayerChangesNothing) {
    Fixture& f = fixture();
    const Scene s = scene();
    const double ref = denseBall().meta.maxDensity;
    f.target.begin(kW, kH);  // cleared, nothing drawn
    f.target.end();
    const GeometryLayer layer = f.target.layer();
    const Image a = f.gpu.volume().render(s, kW, kH, ref),
                b = f.gpu.volume().render(s, kW, kH, ref, &layer);
    EXPECT_EQ(a.rgba, b.rgba);
    GeometryLayer wrong = layer;
    wrong.width = kW + 1;
    EXPECT_THROW(f.gpu.volume().render(s, kW, kH, ref, &wrong), plume::Error);
    ArrowStyle bad;
    EXPECT_THROW(f.arrows.draw(viewFor(s, std::array<double, 3>{-1, -1, -1}.data(),
                                       std::array<double, 3>{1, 1, 1}.data(),
                                       std::array<double, 3>{0, 0, 0}.data(), 1.0),
                               bad),
                 plume::Error);
}

TEST(Arrows, ViewSetupCarriesTheVolumesCamera) {
    const double lo[3] = {-1, -2, -0.5}, hi[3] = {1, 2, 0.5}, o[3] = {0, 0, 0};
    const ViewSetup v = viewFor(scene(), lo, hi, o, 1.5);
    glm::mat4 a, b;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            a[c][r] = v.viewProj[4 * c + r], b[c][r] = v.invViewProj[4 * c + r];
    const glm::mat4 id = a * b;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_NEAR(id[c][r], c == r ? 1.0f : 0.0f, 1e-4f);
    EXPECT_GT(v.nearPlane, 0.0);
    EXPECT_GT(v.farPlane, v.nearPlane);
}

// The viewer's arrows: never computed while off, taken from the step's prefetched product when
// it matches, else computed off the render thread and shown once ready.
TEST(Arrows, ViewerComputesOnlyWhenOnAndNeverBlocks) {
    Fixture& f = fixture();
    std::atomic<int> calls{0};
    ViewerArrows va(
        [&](std::size_t step, const cache::ArrowParams& p) {
            ++calls;
            cache::TrajectoryArrows a = threeArrows();
            a.params = p;
            a.pathlines = 100 + step;
            return a;
        },
        0.08);
    cache::BakedStep step = denseBall();
    step.meta.step = 7;
    Scene s = scene();
    for (int i = 0; i < 5; ++i) va.update(s, &step);  // off: nothing asked
    EXPECT_EQ(calls.load(), 0);

    // On, with a prefetched product of the same parameters: used as it is.
    s.arrows.enabled = true;
    step.arrows = threeArrows();
    step.arrows->params = arrowParams(s.arrows, 0.08);
    va.update(s, &step);
    EXPECT_EQ(calls.load(), 0);

    // Other parameters: asked for once, off the render thread; the frame goes on meanwhile.
    s.arrows.window = 2;
    for (int i = 0; i < 400 && calls.load() == 0; ++i)
        va.update(s, &step), std::this_thread::sleep_for(std::chrono::milliseconds(5));
    for (int i = 0; i < 100; ++i)
        va.update(s, &step), std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_EQ(calls.load(), 1);

    // Drawn through the pass: the layer holds arrow depth.
    double lo[3], hi[3], origin[3];
    f.gpu.volume().bounds(lo, hi, origin);
    f.target.begin(kW, kH);
    va.draw(s, viewFor(s, lo, hi, origin, double(kW) / kH));
    f.target.end();
    const GeometryLayerPixels px = f.target.readBack();
    EXPECT_GT(std::count_if(px.depth.begin(), px.depth.end(), [](float d) { return d < 1.0f; }),
              100);
    // Off again: the pass draws nothing.
    s.arrows.enabled = false;
    f.target.begin(kW, kH);
    va.draw(s, viewFor(s, lo, hi, origin, double(kW) / kH));
    f.target.end();
    const GeometryLayerPixels none = f.target.readBack();
    EXPECT_EQ(std::count_if(none.depth.begin(), none.depth.end(), [](float d) { return d < 1.0f; }),
              0);
}

TEST(Arrows, SceneKeysRoundTripAndDefaultsFollowTheKernelRadius) {
    Scene s;
    EXPECT_FALSE(s.arrows.enabled);
    const cache::ArrowParams d = arrowParams(s.arrows, 0.5);
    EXPECT_EQ(d.window, 3u);
    EXPECT_DOUBLE_EQ(d.threshold, 3 * 1.0 * 1.0);  // window * (2 r)^2, a squared length
    EXPECT_DOUBLE_EQ(d.minLength, 0.125);
    EXPECT_DOUBLE_EQ(arrowWidth(s.arrows, 0.5), 0.5 / 3);
    s.arrows = {true, 4, 0.2, 0.7, 3, 0.05, 2.5, {0.1, 0.2, 0.3}};
    const Scene back = sceneFromJson(sceneToJson(s));
    EXPECT_TRUE(back.arrows.enabled);
    EXPECT_EQ(back.arrows.window, 4u);
    EXPECT_EQ(back.arrows.minLength, 0.2);
    EXPECT_EQ(back.arrows.threshold, 0.7);
    EXPECT_EQ(back.arrows.minClusterSize, 3u);
    EXPECT_EQ(back.arrows.width, 0.05);
    EXPECT_EQ(back.arrows.headSize, 2.5);
    EXPECT_EQ(back.arrows.colour, (std::array<double, 3>{0.1, 0.2, 0.3}));
    EXPECT_EQ(arrowParams(back.arrows, 0.5), (cache::ArrowParams{4, 0.2, 0.7, 3}));
    // null keeps the derived default
    EXPECT_FALSE(sceneFromJson(R"({"arrows": {"threshold": null, "width": null}})")
                     .arrows.threshold.has_value());
    EXPECT_THROW(sceneFromJson(R"({"arrows": {"window": 65}})"), plume::Error);
    EXPECT_THROW(sceneFromJson(R"({"arrows": {"headSize": 0.5}})"), plume::Error);
}
