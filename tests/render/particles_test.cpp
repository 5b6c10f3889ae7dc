// SPDX-License-Identifier: MIT
// Particles as spheres (issue 8): impostor depth against analytic spheres and ellipsoids, the
// depth-Laplacian silhouettes (CPU and shader) on synthetic depth images with known
// discontinuities, highlights, scenes, and reference images of each mode.
#include <gtest/gtest.h>

#include <glm/glm.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "RenderTestSupport.h"
#include "plume/Error.h"
#include "plume/demo/Demo.h"
#include "plume/kernels/Kde.h"
#include "plume/render/FrameRenderer.h"
#include "plume/render/GeometryLayer.h"
#include "plume/render/Headless.h"
#include "plume/render/Silhouettes.h"

using namespace plume;
using namespace plume::render;

namespace {

const bool kPinned = test::pinLlvmpipe();

HeadlessRenderer& gpu() {
    return test::sharedGpu();
}

cache::ParticleSet makeSet(const std::vector<float>& xyz, float spacing = 0.2f) {
    cache::ParticleSet p;
    p.count = xyz.size() / 3;
    p.xyz = xyz;
    p.spacing = spacing;
    for (std::size_t i = 0; i < p.count; ++i) p.ids.push_back(std::int64_t(i));
    p.lo = {1e30f, 1e30f, 1e30f}, p.hi = {-1e30f, -1e30f, -1e30f};
    for (std::size_t i = 0; i < p.count; ++i)
        for (std::size_t a = 0; a < 3; ++a)
            p.lo[a] = std::min(p.lo[a], xyz[3 * i + a]),
            p.hi[a] = std::max(p.hi[a], xyz[3 * i + a]);
    return p;
}

cache::BakedStep stepOf(cache::ParticleSet p) {
    cache::BakedStep s;
    s.particles = std::move(p);
    return s;
}

// A ray through pixel (x, y) (GL rows, bottom first) of a w x h picture made with `v`.
void pixelRay(const ViewSetup& v, int x, int y, int w, int h, glm::dvec3& o, glm::dvec3& d) {
    glm::dmat4 inv;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) inv[c][r] = v.invViewProj[4 * c + r];
    const glm::dvec2 ndc((x + 0.5) / w * 2 - 1, (y + 0.5) / h * 2 - 1);
    const glm::dvec4 a = inv * glm::dvec4(ndc, -1, 1), b = inv * glm::dvec4(ndc, 1, 1);
    o = glm::dvec3(v.eye[0], v.eye[1], v.eye[2]);
    d = glm::normalize(glm::dvec3(b) / b.w - glm::dvec3(a) / a.w);
}

double eyeZ(const ViewSetup& v, const glm::dvec3& p) {
    glm::dmat4 view;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) view[c][r] = v.view[4 * c + r];
    return -(view * glm::dvec4(p, 1)).z;
}

// Nearest hit of ray (o, d) with the ellipsoid {c + M u : |u| <= 1}; the discriminant (relative)
// tells how close to tangent the ray is.
bool hitEllipsoid(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& c,
                  const glm::dmat3& M, double& t, double& disc) {
    const glm::dmat3 inv = glm::inverse(M);
    const glm::dvec3 oo = inv * (o - c), dd = inv * d;
    const double a = glm::dot(dd, dd), b = glm::dot(oo, dd), cc = glm::dot(oo, oo) - 1;
    disc = (b * b - a * cc) / (a * a);
    if (disc < 0) return false;
    t = (-b - std::sqrt(b * b - a * cc)) / a;
    return true;
}

struct Glyph {
    glm::dvec3 c;
    glm::dmat3 M;
};

// Renders `glyphs` (as the scene draws them) into a geometry layer and compares every pixel's
// depth with the analytic nearest hit.
void checkDepth(const cache::ParticleSet& set, const std::vector<Glyph>& glyphs, Scene scene,
                const char* what, double tolerance = 2e-5) {
    const int w = 160, h = 120;
    FrameRenderer& fr = gpu().frame();
    fr.upload(stepOf(set));
    const ViewSetup view = fr.view(scene, double(w) / h);
    GeometryTarget target;
    target.begin(w, h);
    fr.particles().draw(scene, view, w, h);
    target.end();
    const GeometryLayerPixels px = target.readBack();
    int covered = 0, compared = 0;
    double maxErr = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            glm::dvec3 o, d;
            pixelRay(view, x, y, w, h, o, d);
            double best = 1e300, disc = 0;
            for (const Glyph& g : glyphs) {
                double t, dc;
                if (hitEllipsoid(o, d, g.c, g.M, t, dc) && t < best) best = t, disc = dc;
            }
            const float depth = px.depth[std::size_t(y) * w + std::size_t(x)];
            const bool hit = best < 1e300;
            // Rays that graze a rim may go either way in float: only clear hits and misses count.
            const bool clear = !hit || disc > 1e-4;
            if (!clear) continue;
            if (!hit) {
                ASSERT_EQ(depth, 1.0f)
                    << what << ": pixel " << x << "," << y << " drawn but the analytic ray misses";
                continue;
            }
            ASSERT_LT(depth, 1.0f) << what << ": pixel " << x << "," << y << " missed";
            ++covered;
            const double expect = eyeZ(view, o + best * d);
            const double got = linearDepth(depth, view.nearPlane, view.farPlane);
            maxErr = std::max(maxErr, std::abs(got - expect));
            ++compared;
        }
    EXPECT_GT(covered, 50) << what;
    // Float32 window depth and a float ray over a near/far ratio of a few: ~1e-5 of the depth
    // range (thin ellipsoids amplify the ray's rounding near their rims: 2e-4 there).
    EXPECT_LT(maxErr, tolerance * (view.farPlane - view.nearPlane))
        << what << ": " << compared << " pixels";
}

}  // namespace

TEST(Impostors, SphereDepthMatchesAnalyticSpheres) {
    const std::vector<float> xyz = {0,      0,     0,    0.3f,  0.1f, 0.05f,
                                    -0.25f, -0.2f, 0.1f, 0.05f, 0.3f, -0.2f};
    Scene s;
    s.mode = RenderMode::Spheres;
    s.particles.radius = 0.15;
    std::vector<Glyph> g;
    for (std::size_t i = 0; i < 4; ++i)
        g.push_back({{xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}, glm::dmat3(0.15)});
    checkDepth(makeSet(xyz), g, s, "spheres");
    s.camera.azimuthDeg = 200, s.camera.elevationDeg = -50, s.camera.fovDeg = 60;
    checkDepth(makeSet(xyz), g, s, "spheres, another view");
}

TEST(Impostors, PerParticleRadiusAndEllipsoidDepth) {
    const std::vector<float> xyz = {0, 0, 0, 0.4f, 0, 0};
    cache::ParticleSet set = makeSet(xyz);
    set.radius = {0.2f, 0.1f};
    Scene s;
    s.mode = RenderMode::Spheres;
    checkDepth(set, {{{0, 0, 0}, glm::dmat3(0.2)}, {{0.4, 0, 0}, glm::dmat3(0.1)}}, s,
               "radius attribute");

    // A rotated ellipsoid and an axis-aligned one (axes in units of the radius, columns).
    cache::ParticleSet e = makeSet(xyz);
    const double c = std::cos(0.6), sn = std::sin(0.6);
    const glm::dmat3 A(glm::dvec3(c, sn, 0) * 1.0, glm::dvec3(-sn, c, 0) * 0.4,
                       glm::dvec3(0, 0, 1) * 0.25);
    const glm::dmat3 B(glm::dvec3(0.3, 0, 0), glm::dvec3(0, 1.0, 0), glm::dvec3(0, 0, 0.5));
    for (const glm::dmat3* m : {&A, &B})
        for (int col = 0; col < 3; ++col)
            for (int k = 0; k < 3; ++k) e.axes.push_back(float((*m)[col][k]));
    s.particles.radius = 0.15;
    checkDepth(e, {{{0, 0, 0}, A * 0.15}, {{0.4, 0, 0}, B * 0.15}}, s, "ellipsoids", 2e-4);
    // Close up: the glyphs are too large for point sprites and the instanced quads draw them.
    // The eye is inside the data's bounding sphere, so the near plane drops to 1e-3 of the
    // distance and the float window depth resolves ~1e-4 of the range at the glyphs.
    s.camera.distance = 0.5;
    checkDepth(makeSet(xyz), {{{0, 0, 0}, glm::dmat3(0.15)}, {{0.4, 0, 0}, glm::dmat3(0.15)}}, s,
               "quads", 5e-4);
    EXPECT_TRUE(gpu().frame().particles().usedQuads());
}

TEST(Silhouettes, LaplacianMarksTheNearSideOnly) {
    // A near square (z = 2) on a far background (z = 5), a step between two planes (3 | 4), a
    // tilted plane (a ramp) and a crease (a V of slopes): known discontinuities.
    const int w = 40, h = 30;
    std::vector<float> z(std::size_t(w) * h, 5.0f);
    auto at = [&](int x, int y) -> float& { return z[std::size_t(y) * w + std::size_t(x)]; };
    for (int y = 5; y < 12; ++y)
        for (int x = 5; x < 12; ++x) at(x, y) = 2.0f;
    for (int y = 15; y < 30; ++y)
        for (int x = 0; x < 20; ++x) at(x, y) = x < 10 ? 3.0f : 4.0f;
    for (int y = 15; y < 30; ++y)
        for (int x = 20; x < 40; ++x)
            at(x, y) = 1.0f + 0.01f * float(std::abs(x - 30));  // crease at x = 30
    const auto e = depthEdges(z, w, h, 0.5);
    auto edge = [&](int x, int y) { return e[std::size_t(y) * w + std::size_t(x)] != 0; };
    // The square's own rim pixels are edges (their neighbours lie behind), the background
    // around it is not: one line, on the near side.
    for (int i = 5; i < 12; ++i) {
        EXPECT_TRUE(edge(i, 5) && edge(i, 11) && edge(5, i) && edge(11, i)) << i;
        EXPECT_FALSE(edge(i, 4) || edge(i, 12) || edge(4, i) || edge(12, i)) << i;
    }
    EXPECT_FALSE(edge(8, 8)) << "inside the square";
    for (int y = 16; y < 29; ++y) {
        EXPECT_TRUE(edge(9, y)) << "near side of the step, row " << y;
        EXPECT_FALSE(edge(10, y)) << "far side of the step, row " << y;
        EXPECT_FALSE(edge(5, y) || edge(15, y)) << "flat planes, row " << y;
        for (int x = 21; x < 39; ++x)
            EXPECT_FALSE(edge(x, y)) << "ramp and crease, small slopes: " << x << "," << y;
    }
    // The Laplacian's values: 3 neighbours behind by 1 at the step; a ramp of slope s gives 3s.
    const auto l = depthLaplacian(z, w, h);
    EXPECT_FLOAT_EQ(l[20 * w + 9], 3.0f);
    EXPECT_FLOAT_EQ(l[20 * w + 10], 0.0f);
    EXPECT_NEAR(l[20 * w + 25], 0.03f, 1e-6);
    EXPECT_NEAR(l[20 * w + 30], 0.06f, 1e-6) << "the crease's valley: both sides rise";
    // The threshold is a dial: above the step's 3, only the square's rim (3 .. 8 x 3) remains.
    const auto e4 = depthEdges(z, w, h, 3.5);
    EXPECT_FALSE(e4[20 * w + 9]);
    EXPECT_TRUE(e4[5 * w + 5]);
    // Linearisation round trip.
    for (double zz : {0.5, 1.0, 3.0, 7.9})
        EXPECT_NEAR(linearDepth(windowDepth(zz, 0.5, 8.0), 0.5, 8.0), zz, 1e-12);
}

TEST(Silhouettes, ShaderMatchesTheCpuEdges) {
    const int w = 64, h = 48;
    const double n = 0.5, f = 8.0;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<float> z(std::size_t(w) * h);
    // Blocks of random depth (discontinuities of random heights) over a gentle ramp.
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) z[std::size_t(y) * w + std::size_t(x)] = float(1.0 + 0.005 * x);
    for (int k = 0; k < 12; ++k) {
        const int x0 = int(u(rng) * w), y0 = int(u(rng) * h), s = 3 + int(u(rng) * 10);
        const float d = float(1.0 + 6.0 * u(rng));
        for (int y = y0; y < std::min(h, y0 + s); ++y)
            for (int x = x0; x < std::min(w, x0 + s); ++x)
                z[std::size_t(y) * w + std::size_t(x)] = d;
    }
    // The GPU reads window depth in float: compare with the CPU on the depths it sees.
    std::vector<float> window(z.size()), seen(z.size());
    for (std::size_t i = 0; i < z.size(); ++i) {
        window[i] = float(windowDepth(z[i], n, f));
        seen[i] = float(linearDepth(window[i], n, f));
    }
    for (double threshold : {0.05, 0.4, 2.0}) {
        const auto cpu = depthEdges(seen, w, h, threshold);
        const auto gpuEdges = gpu().frame().depthEdgesOnGpu(window, w, h, n, f, threshold);
        const auto lap = depthLaplacian(seen, w, h);
        int diff = 0, edges = 0;
        for (std::size_t i = 0; i < cpu.size(); ++i) {
            edges += cpu[i];
            // Float rounding may only flip pixels whose Laplacian is within 1e-3 of the threshold.
            if (cpu[i] != gpuEdges[i] && std::abs(lap[i] - threshold) > 1e-3) ++diff;
        }
        EXPECT_EQ(diff, 0) << "threshold " << threshold;
        EXPECT_GT(edges, 20) << "threshold " << threshold;
    }
}

TEST(Frames, SilhouettesOutlineSpheresAndHighlightsShow) {
    std::vector<float> xyz = {0, 0, 0, 0.3f, 0, 0, -0.3f, 0, 0};
    Scene s;
    s.mode = RenderMode::Spheres;
    s.particles.radius = 0.12;
    s.particles.shading = Shading::None;
    s.particles.colour = {0.5, 0.5, 0.5};
    s.background = {1, 1, 1};
    FrameRenderer& fr = gpu().frame();
    fr.upload(stepOf(makeSet(xyz)));
    const Image plain = fr.render(s, 120, 80, 1.0);
    s.depthSilhouettes.enabled = true;
    const Image edged = fr.render(s, 120, 80, 1.0);
    auto count = [](const Image& im, std::array<int, 3> c) {
        int k = 0;
        for (std::size_t p = 0; p < im.rgba.size(); p += 4)
            k += im.rgba[p] == c[0] && im.rgba[p + 1] == c[1] && im.rgba[p + 2] == c[2];
        return k;
    };
    EXPECT_EQ(count(plain, {0, 0, 0}), 0);
    EXPECT_GT(count(edged, {0, 0, 0}), 100) << "outlines";
    EXPECT_EQ(count(plain, {255, 255, 255}), count(edged, {255, 255, 255}))
        << "lines fall on the spheres, not the background";
    // Highlight the middle particle: bright, in every mode.
    const std::uint8_t mask[3] = {0, 1, 0};
    fr.setHighlight(mask);
    for (RenderMode m : {RenderMode::Spheres, RenderMode::Points}) {
        s.mode = m;
        const Image hl = fr.render(s, 120, 80, 1.0);
        int bright = 0;
        for (std::size_t p = 0; p < hl.rgba.size(); p += 4)
            bright += hl.rgba[p] == 255 && hl.rgba[p + 1] == 51 && hl.rgba[p + 2] == 204;
        EXPECT_GT(bright, 5) << renderModeName(m);
    }
    EXPECT_THROW(fr.setHighlight(std::vector<std::uint8_t>(2, 1)), plume::Error);
}

TEST(Frames, EmptyAndDegenerateSetsStayFinite) {
    Scene s;
    s.mode = RenderMode::Spheres;
    s.depthSilhouettes.enabled = true;
    s.background = {0.2, 0.4, 0.6};
    FrameRenderer& fr = gpu().frame();
    fr.upload(stepOf(makeSet({})));
    const Image empty = fr.render(s, 32, 32, 0.0);
    for (std::size_t p = 0; p < empty.rgba.size(); p += 4) ASSERT_EQ(empty.rgba[p + 2], 153);
    // One particle; coincident particles; a zero and a NaN radius: finite pictures, no crash.
    cache::ParticleSet one = makeSet({0, 0, 0, 0, 0, 0, 0, 0, 0, 1e-3f, 0, 0});
    one.radius = {0.1f, 0.1f, 0.0f, std::nanf("")};
    fr.upload(stepOf(one));
    const Image im = fr.render(s, 64, 48, 0.0);
    int drawn = 0;
    for (std::size_t p = 0; p < im.rgba.size(); p += 4) drawn += im.rgba[p + 2] != 153;
    EXPECT_GT(drawn, 50);
}

TEST(Scenes, ParticleKeysRoundTripAndClearErrors) {
    Scene s;
    s.mode = RenderMode::Points;
    s.particles.colourAttribute = "velocity[1]";
    s.particles.colourRange = std::array<double, 2>{-1, 2};
    s.particles.colourMap = "magma";
    s.particles.radius = 0.01;
    s.particles.tensorAttribute = "stress";
    s.particles.shading = Shading::Gooch;
    s.depthSilhouettes = {true, 0.3};
    const Scene back = sceneFromJson(sceneToJson(s));
    EXPECT_EQ(back.mode, RenderMode::Points);
    EXPECT_EQ(back.particles.colourAttribute, "velocity[1]");
    EXPECT_EQ(*back.particles.colourRange, (std::array<double, 2>{-1, 2}));
    EXPECT_EQ(back.particles.colourMap, "magma");
    EXPECT_EQ(back.particles.shading, Shading::Gooch);
    EXPECT_TRUE(back.depthSilhouettes.enabled);
    EXPECT_DOUBLE_EQ(back.depthSilhouettes.threshold, 0.3);
    EXPECT_FALSE(back.needsDensity());
    EXPECT_FALSE(back.needsGradient());
    ASSERT_TRUE(back.particleRequest());
    EXPECT_TRUE(back.particleRequest()->tensor.empty()) << "points draw no ellipsoids";
    for (const char* bad :
         {R"({"mode": "cubes"})", R"({"particles": {"radius": -1}})",
          R"({"particles": {"colourRange": [2, 1]}})", R"({"particles": {"nope": 1}})",
          R"({"depthSilhouettes": {"threshold": 99}})"}) {
        try {
            sceneFromJson(bad, "x.json");
            ADD_FAILURE() << bad;
        } catch (const plume::Error& e) {
            EXPECT_NE(std::string(e.what()).find("x.json"), std::string::npos) << e.what();
        }
    }
}

// Reference images of each particle mode on a small Karman demo step (RenderTestSupport.h).
namespace {

struct Karman {
    cache::BakedStep step;  // particles (speed) + density, for the volume-mode markers
};

const Karman& karman() {
    static const Karman k = [] {
        std::vector<float> xyz, vel;
        demo::DemoOptions o;
        o.particles = 6000, o.steps = 12, o.seed = 1;
        int frame = 0;
        const auto seed = demo::generate("karman", o, [&](const demo::Frame& f) {
            if (frame++ != 2) return;  // an early frame: the cloud is still compact
            xyz.assign(f.xyz.begin(), f.xyz.end());
            vel.assign(f.velocity.begin(), f.velocity.end());
        });
        const double r = kernels::kernelRadius(seed.volume, xyz.size() / 3, 12.0);
        Karman out;
        cache::ParticleSet p = makeSet(xyz, float(r / 12.0));
        p.colourName = "speed";
        for (std::size_t i = 0; i < p.count; ++i)
            p.colour.push_back(std::hypot(vel[3 * i], vel[3 * i + 1], vel[3 * i + 2]));
        p.colourRange = {*std::min_element(p.colour.begin(), p.colour.end()),
                         *std::max_element(p.colour.begin(), p.colour.end())};
        // A tensor along the flow: I + 4 v v^T / |v|^2 (ellipsoids stretched along the velocity).
        for (std::size_t i = 0; i < p.count; ++i) {
            const double v[3] = {vel[3 * i], vel[3 * i + 1], vel[3 * i + 2]};
            const double vv = std::max(v[0] * v[0] + v[1] * v[1] + v[2] * v[2], 1e-30);
            std::array<double, 9> t{};
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    t[std::size_t(3 * a + b)] = (a == b ? 1.0 : 0.0) + 4.0 * v[a] * v[b] / vv;
            const cache::Eigen3 e = cache::symmetricEigen(t);
            for (int col = 0; col < 3; ++col)
                for (int c = 0; c < 3; ++c)
                    p.axes.push_back(float(e.vectors[std::size_t(3 * col + c)] *
                                           std::abs(e.values[std::size_t(col)]) / 2.5));
        }
        out.step.blocks = kernels::bakeBinned(xyz, {r, r / 4, false});
        out.step.frame = {{0, 0, 0}, r / 4};
        out.step.meta.maxDensity = out.step.blocks.maxDensity;
        out.step.particles = std::move(p);
        return out;
    }();
    return k;
}

void checkParticleBaseline(const std::string& name, const Scene& scene, bool ellipsoids = false,
                           bool highlight = false) {
    cache::BakedStep s = karman().step;
    if (!ellipsoids) s.particles->axes.clear();
    FrameRenderer& fr = gpu().frame();
    fr.upload(s);
    if (highlight) {
        std::vector<std::uint8_t> mask(s.particles->count, 0);
        for (std::size_t i = 0; i < mask.size(); i += 500) mask[i] = 1;
        fr.setHighlight(mask);
    }
    test::expectBaseline(name, fr.render(scene, 240, 160, s.meta.maxDensity));
}

Scene particleScene(RenderMode mode) {
    Scene s;
    s.mode = mode;
    s.camera.elevationDeg = 55;
    s.particles.colourAttribute = "speed";
    return s;
}

}  // namespace

TEST(ParticleBaselines, Spheres) {
    checkParticleBaseline("particles_spheres", particleScene(RenderMode::Spheres));
}

TEST(ParticleBaselines, Points) {
    checkParticleBaseline("particles_points", particleScene(RenderMode::Points));
}

TEST(ParticleBaselines, EllipsoidsGooch) {
    Scene s = particleScene(RenderMode::Spheres);
    s.particles.shading = Shading::Gooch;
    s.particles.colourMap = "coolwarm";
    checkParticleBaseline("particles_ellipsoids", s, true);
}

TEST(ParticleBaselines, DepthSilhouettesAndHighlights) {
    Scene s = particleScene(RenderMode::Spheres);
    s.depthSilhouettes.enabled = true;
    s.particles.shading = Shading::None;
    checkParticleBaseline("particles_silhouettes", s, false, true);
}

TEST(ParticleBaselines, VolumeWithHighlightMarkers) {
    Scene s = particleScene(RenderMode::Volume);
    s.shading = Shading::None;
    checkParticleBaseline("particles_volume_markers", s, false, true);
}

TEST(Frames, DepthSilhouettesRunOverTheVolumesFirstHit) {
    cache::BakedStep s = karman().step;
    s.particles.reset();
    FrameRenderer& fr = gpu().frame();
    fr.upload(s);
    Scene sc;
    sc.shading = Shading::None;
    sc.camera.elevationDeg = 55;
    const Image plain = fr.render(sc, 160, 120, s.meta.maxDensity);
    sc.depthSilhouettes = {true, 0.05};
    const Image edged = fr.render(sc, 160, 120, s.meta.maxDensity);
    int black = 0, changed = 0;
    for (std::size_t p = 0; p < edged.rgba.size(); p += 4) {
        const bool isBlack = edged.rgba[p] == 0 && edged.rgba[p + 1] == 0 && edged.rgba[p + 2] == 0;
        black += isBlack;
        changed +=
            !isBlack && (edged.rgba[p] != plain.rgba[p] || edged.rgba[p + 1] != plain.rgba[p + 1]);
    }
    EXPECT_GT(black, 100) << "the volume's outline";
    EXPECT_EQ(changed, 0) << "silhouettes only add black lines";
    // The same frame without silhouettes is the raycaster's own picture.
    fr.volume().upload(s);
    EXPECT_EQ(compareImages(plain, fr.volume().render(sc, 160, 120, s.meta.maxDensity), 0).maxAbs,
              0.0);
}
