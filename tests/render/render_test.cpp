// SPDX-License-Identifier: MIT
// The raycaster: eq. 3 against the golden values, the colour maps, scenes, and the GPU path
// (headless EGL) against the double-precision CPU reference, pixel by pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "RenderTestSupport.h"
#include "plume/Error.h"
#include "plume/kernels/Kde.h"
#include "plume/render/ColourMap.h"
#include "plume/render/Headless.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
using namespace plume::render;

namespace {

// A few particles baked into a step (frame origin `origin`, voxel h).
cache::BakedStep bake(const std::vector<float>& xyz, double r, double h, bool gradient,
                      std::array<double, 3> origin = {0, 0, 0}) {
    cache::BakedStep s;
    s.blocks = kernels::bakeBinned(xyz, {r, h, gradient});
    s.frame = {origin, h};
    s.hasGradient = gradient;
    s.meta.maxDensity = s.blocks.maxDensity;
    return s;
}

cache::BakedStep blob(bool gradient, std::array<double, 3> origin = {0, 0, 0}) {
    std::mt19937 rng(11);
    std::normal_distribution<float> g(0.0f, 0.12f);
    std::vector<float> xyz;
    for (int i = 0; i < 400; ++i) xyz.insert(xyz.end(), {g(rng), g(rng) * 0.6f, g(rng) * 0.8f});
    xyz.insert(xyz.end(), {0.45f, 0.0f, 0.0f});  // a lone particle off to the side
    return bake(xyz, 0.15, 0.15 / 4, gradient, origin);
}

HeadlessRenderer& gpu() {
    static HeadlessRenderer r;  // fails the test (throws) when no headless GL 4.5 exists
    return r;
}

void expectClose(const Image& a, const Image& b, const std::string& what) {
    const ImageDifference d = compareImages(a, b, 3);
    EXPECT_LT(d.fractionOver, 0.01)
        << what << ": max " << d.maxAbs << " mean " << d.meanAbs << " psnr " << d.psnr;
    EXPECT_GT(d.psnr, 38.0) << what;
}

}  // namespace

TEST(Emphasis, MatchesTheGoldenValues) {
    std::ifstream in(plume::test::testData() / "golden/kde_eq1_eq2_eq3.json");
    ASSERT_TRUE(in) << "golden file missing";
    const auto j = nlohmann::json::parse(in);
    int n = 0;
    for (const auto& c : j.at("emphasis").at("cases")) {
        const EmphasisRange e{c["rho_min"], c["rho_max"], c["alpha1"], c["alpha2"]};
        const double want = c["alpha"];
        EXPECT_NEAR(emphasisAlpha(c["rho"], e), want, 1e-12 * std::max(1.0, want)) << c.dump();
        ++n;
    }
    EXPECT_GT(n, 20);
}

TEST(Emphasis, IsFiniteAndBoundedEverywhere) {
    for (double lo : {0.0, 0.2, 1.0})
        for (double hi : {0.0, 0.5, 1.0})
            for (double rho :
                 {-1.0, 0.0, 1e-300, 0.2, 0.5, 1.0, 2.0, std::nan(""), double(INFINITY)}) {
                const double a = emphasisAlpha(rho, {lo, hi, 0.7, 0.1});
                ASSERT_TRUE(std::isfinite(a) && a >= 0 && a <= 1) << lo << " " << hi << " " << rho;
            }
}

TEST(Emphasis, OpacityCorrectionComposes) {
    EXPECT_DOUBLE_EQ(correctOpacity(0.3, 1.0, 1.0), 0.3);
    EXPECT_EQ(correctOpacity(0.0, 0.25, 1.0), 0.0);
    EXPECT_EQ(correctOpacity(1.0, 0.25, 1.0), 1.0);
    const double half = correctOpacity(0.3, 0.5, 1.0);
    EXPECT_NEAR(1 - (1 - half) * (1 - half), 0.3, 1e-15);  // two half steps = one full step
}

TEST(ColourMaps, PublishedEndpointsAndInterpolation) {
    const ColourMap& v = colourMap("viridis");
    EXPECT_NEAR(v.at(0)[0], 0.267004, 1e-6);
    EXPECT_NEAR(v.at(1)[2], 0.143936, 1e-6);
    EXPECT_NEAR(colourMap("greys").at(0.5)[1], 0.5, 2e-3);
    for (const char* name : {"viridis", "magma", "inferno", "plasma", "coolwarm", "greys"})
        EXPECT_NO_THROW(colourMap(name));
    EXPECT_THROW(colourMap("jet"), plume::Error);
    const auto mid = v.at(0.5 / 255.0);
    EXPECT_NEAR(mid[0], 0.5 * (v.table[0][0] + v.table[1][0]), 1e-6);
    EXPECT_EQ(v.at(std::nan(""))[0], v.table[0][0]);
}

TEST(Scenes, RoundTripAndClearErrors) {
    Scene s;
    s.colourMap = "magma", s.shading = Shading::Gooch, s.silhouettes = true,
    s.emphasis = {0.3, 0.4, 0.2, 0.01};
    s.camera.azimuthDeg = 75, s.camera.target = std::array<double, 3>{1e8, 2, 3};
    const Scene back = sceneFromJson(sceneToJson(s));
    EXPECT_EQ(back.colourMap, "magma");
    EXPECT_EQ(back.shading, Shading::Gooch);
    EXPECT_TRUE(back.silhouettes);
    EXPECT_EQ(back.emphasis.rhoMin, 0.3);
    EXPECT_EQ((*back.camera.target)[0], 1e8);
    for (const auto& [text, says] : std::vector<std::pair<std::string, std::string>>{
             {R"({"shading": "toon"})", "unknown shading"},
             {R"({"colourMap": "jet"})", "unknown colour map"},
             {R"({"emphasis": {"rhoMin": 1.5}})", "emphasis.rhoMin"},
             {R"({"emphasis": {"rhoMin": 0.6, "rhoMax": 0.5}})", "rhoMin exceeds rhoMax"},
             {R"({"cmaera": {}})", "'cmaera'"},
             {R"({"rayStep": 0})", "rayStep"},
             {"[1, 2]", "top level"},
             {"{", "parse"}}) {
        try {
            sceneFromJson(text, "s.json");
            ADD_FAILURE() << text;
        } catch (const plume::Error& e) {
            EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("s.json"), std::string::npos) << e.what();
        }
    }
}

TEST(Raycaster, GpuMatchesTheCpuReferenceForEachEffect) {
    const cache::BakedStep withGrad = blob(true), noGrad = blob(false);
    const double ref = withGrad.meta.maxDensity;
    struct Case {
        const char* name;
        Scene scene;
        bool gradient;
    };
    std::vector<Case> cases;
    Scene base;
    base.shading = Shading::None;
    base.emphasis = {0.0, 1.0, 0.6, 0.05};
    base.background = {0.1, 0.1, 0.15};
    base.camera.distance = 1.6;
    cases.push_back({"plain", base, false});
    Scene emph = base;
    emph.emphasis = {0.3, 0.6, 0.9, 0.02};
    emph.colourMap = "inferno";
    cases.push_back({"emphasis", emph, false});
    Scene phong = base;
    phong.shading = Shading::Phong;
    cases.push_back({"phong", phong, true});
    cases.push_back({"phong central differences", phong, false});
    Scene gooch = base;
    gooch.shading = Shading::Gooch;
    cases.push_back({"gooch", gooch, true});
    Scene sil = emph;
    sil.silhouettes = true;
    sil.silhouetteThreshold = 0.3;
    cases.push_back({"silhouettes", sil, true});
    Scene fine = base;
    fine.rayStep = 0.25;
    fine.camera.azimuthDeg = -60, fine.camera.elevationDeg = 50;
    cases.push_back({"fine step, other view", fine, false});
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const cache::BakedStep& s = c.gradient ? withGrad : noGrad;
        gpu().volume().upload(s);
        const Image g = gpu().volume().render(c.scene, 96, 64, ref);
        const Image r = renderReference(s, c.scene, 96, 64, ref);
        expectClose(g, r, c.name);
        // The picture is not just background.
        EXPECT_GT(compareImages(g, renderReference(cache::BakedStep{}, c.scene, 96, 64, ref), 3)
                      .fractionOver,
                  0.05);
    }
}

TEST(Raycaster, EmptySpaceSkippingDoesNotChangeThePicture) {
    const cache::BakedStep s = blob(true);
    Scene a;
    a.shading = Shading::Phong;
    Scene b = a;
    b.emptySpaceSkipping = false;
    gpu().volume().upload(s);
    const Image skip = gpu().volume().render(a, 128, 96, s.meta.maxDensity);
    const Image all = gpu().volume().render(b, 128, 96, s.meta.maxDensity);
    EXPECT_GT(compareImages(skip, all, 0).psnr, 50.0);
}

TEST(Raycaster, HugeOffsetsRenderLikeTheOrigin) {
    const cache::BakedStep near0 = blob(true), far = blob(true, {1e8, -3e7, 5e6});
    Scene s;
    s.shading = Shading::Gooch;
    gpu().volume().upload(near0);
    const Image a = gpu().volume().render(s, 96, 64, near0.meta.maxDensity);
    gpu().volume().upload(far);
    const Image b = gpu().volume().render(s, 96, 64, far.meta.maxDensity);
    EXPECT_EQ(compareImages(a, b, 0).maxAbs, 0.0);
}

TEST(Raycaster, EmptyStepsAndZeroGradientsStayFinite) {
    Scene s;
    s.shading = Shading::Phong;
    s.silhouettes = true;
    s.background = {0.2, 0.4, 0.6};
    gpu().volume().upload(cache::BakedStep{});
    const Image empty = gpu().volume().render(s, 32, 32, 0.0);  // no reference either
    for (std::size_t p = 0; p < empty.rgba.size(); p += 4) {
        ASSERT_EQ(empty.rgba[p], 51);
        ASSERT_EQ(empty.rgba[p + 2], 153);
    }
    // A step whose gradient is zero everywhere: no normal, so no shading and no edges, and the
    // same picture as unshaded.
    cache::BakedStep flat = blob(true);
    std::fill(flat.blocks.gradient.begin(), flat.blocks.gradient.end(), 0.0f);
    Scene none = s;
    none.shading = Shading::None;
    none.silhouettes = false;
    gpu().volume().upload(flat);
    const Image shaded = gpu().volume().render(s, 64, 48, flat.meta.maxDensity);
    const Image plain = gpu().volume().render(none, 64, 48, flat.meta.maxDensity);
    EXPECT_EQ(compareImages(shaded, plain, 0).maxAbs, 0.0);
    expectClose(shaded, renderReference(flat, s, 64, 48, flat.meta.maxDensity), "zero gradient");
}

TEST(Raycaster, DISABLED_WritePictures) {
    for (bool g : {false, true}) {
        const cache::BakedStep s = blob(g);
        Scene sc;
        sc.camera.distance = 1.6;
        sc.shading = g ? Shading::Phong : Shading::None;
        gpu().volume().upload(s);
        writePng(gpu().volume().render(sc, 256, 192, s.meta.maxDensity),
                 g ? "/tmp/blob_phong.png" : "/tmp/blob_plain.png");
    }
}
