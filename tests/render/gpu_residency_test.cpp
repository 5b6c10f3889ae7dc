// SPDX-License-Identifier: MIT
// The volumes kept on the GPU within its budget (issue 15 item 3, `plume view --gpu-memory`):
// VolumeRenderer::show keeps uploaded steps resident, least recently shown evicted first, so that
// the resident bytes never exceed the budget while looping over more steps than fit; a second
// pass over steps that fit uploads nothing and draws the same pictures; a step over the budget by
// itself is still drawn, alone, and said; eviction deletes the textures (GL says the names are
// gone); another form of the same step is another key.
#include <gtest/gtest.h>

#include <epoxy/gl.h>

#include <algorithm>
#include <random>
#include <vector>

#include "RenderTestSupport.h"
#include "plume/cache/BrickVolume.h"
#include "plume/kernels/Kde.h"
#include "plume/render/Headless.h"
#include "plume/render/VolumeRenderer.h"

using namespace plume;
using namespace plume::render;

namespace {

/// Step `i` of a small sequence: a blob that drifts with i, as blocks (the vdb form) or u16 bricks.
cache::BakedStep step(int i, bool compact = true) {
    std::mt19937 rng(unsigned(7 + i));
    std::normal_distribution<float> g(0.0f, 0.1f);
    std::vector<float> xyz;
    for (int p = 0; p < 1200; ++p)
        xyz.insert(xyz.end(), {g(rng) + 0.03f * float(i), g(rng) * 0.6f, g(rng) * 0.8f});
    cache::BakedStep s;
    const double r = 0.1, h = r / 4;
    s.blocks = kernels::bakeBinned(xyz, {r, h, false});
    s.frame = {{0, 0, 0}, h};
    s.meta.step = i;
    s.meta.source = "gpu-residency-test";
    s.meta.maxDensity = s.blocks.maxDensity;
    if (compact) {
        s.bricks = cache::quantise(cache::buildBrickVolume(s.blocks, s.frame),
                                   cache::TexelFormat::U16, s.meta.maxDensity);
        s.blocks = {};
    }
    return s;
}

Image picture(const cache::BakedStep& s) {
    Scene scene;
    scene.camera.azimuthDeg = 30, scene.camera.elevationDeg = 20;
    return test::sharedGpu().volume().render(scene, 96, 80, s.meta.maxDensity);
}

double coverage(const Image& img) {
    std::size_t n = 0;
    for (std::size_t p = 0; p < img.rgba.size(); p += 4)
        n += img.rgba[p] < 250 || img.rgba[p + 1] < 250 || img.rgba[p + 2] < 250;
    return double(n) / double(img.rgba.size() / 4);
}

/// The most bytes one of `steps` keeps resident (each shown alone).
std::size_t largest(const std::vector<cache::BakedStep>& steps) {
    VolumeRenderer& v = test::sharedGpu().volume();
    v.setGpuBudget(0);
    std::size_t most = 0;
    for (const cache::BakedStep& s : steps) {
        v.show(s);
        most = std::max(most, v.residency().residentBytes);
    }
    return most;
}

std::vector<cache::BakedStep> sequence(int n) {
    std::vector<cache::BakedStep> steps;
    for (int i = 0; i < n; ++i) steps.push_back(step(i));
    return steps;
}

}  // namespace

TEST(GpuResidency, ResidentBytesNeverExceedTheBudgetWhileLoopingOverMoreStepsThanFit) {
    const std::vector<cache::BakedStep> steps = sequence(6);
    const std::size_t budget = largest(steps) * 5 / 2;  // two steps fit, never three
    VolumeRenderer& v = test::sharedGpu().volume();
    v.setGpuBudget(budget);
    const GpuResidency before = v.residency();
    for (int pass = 0; pass < 2; ++pass)
        for (const cache::BakedStep& s : steps) {
            SCOPED_TRACE("pass " + std::to_string(pass) + " step " + std::to_string(s.meta.step));
            v.show(s);
            const GpuResidency g = v.residency();
            EXPECT_LE(g.residentBytes, budget);
            EXPECT_GE(g.residentSteps, 1u);  // the step drawn is always resident
            EXPECT_LE(g.residentSteps, 2u);
            EXPECT_EQ(g.overBudgetBytes, 0u);
            EXPECT_GT(coverage(picture(s)), 0.02);
        }
    const GpuResidency after = v.residency();
    // LRU over a loop longer than the budget: every show is an upload, evicting the oldest.
    EXPECT_EQ(after.uploads - before.uploads, 12u);
    EXPECT_GE(after.evictions - before.evictions, 10u);
}

TEST(GpuResidency, ASecondPassOverStepsThatFitUploadsNothingAndDrawsTheSamePictures) {
    const std::vector<cache::BakedStep> steps = sequence(4);
    VolumeRenderer& v = test::sharedGpu().volume();
    v.setGpuBudget(largest(steps) * 4 + 4096);
    std::vector<Image> first;
    const GpuResidency start = v.residency();
    for (const cache::BakedStep& s : steps) {
        v.show(s);
        first.push_back(picture(s));
    }
    const GpuResidency mid = v.residency();
    EXPECT_EQ(mid.residentSteps, 4u);
    for (std::size_t i = 0; i < steps.size(); ++i) {
        EXPECT_FALSE(v.show(steps[i])) << "step " << i << " was uploaded again";
        EXPECT_EQ(v.stats().uploadSeconds, 0.0);
        const Image again = picture(steps[i]);
        EXPECT_EQ(again.rgba, first[i].rgba) << "step " << i << " drew another picture";
    }
    const GpuResidency end = v.residency();
    EXPECT_EQ(end.uploads, mid.uploads);
    EXPECT_EQ(end.residentShows - mid.residentShows, 4u);
    EXPECT_EQ(end.evictions, start.evictions);
    // The pictures differ from step to step: the resident steps are not one volume shown four
    // times.
    EXPECT_NE(first[0].rgba, first[3].rgba);
}

TEST(GpuResidency, AStepOverTheBudgetByItselfIsDrawnAloneAndSaysSo) {
    const std::vector<cache::BakedStep> steps = sequence(2);
    VolumeRenderer& v = test::sharedGpu().volume();
    v.setGpuBudget(1024);  // less than any step
    v.show(steps[0]);
    GpuResidency g = v.residency();
    EXPECT_EQ(g.residentSteps, 1u);
    EXPECT_GT(g.overBudgetBytes, 1024u);
    EXPECT_EQ(g.overBudgetBytes, g.residentBytes);
    EXPECT_GT(coverage(picture(steps[0])), 0.02) << "still a picture";
    v.show(steps[1]);
    g = v.residency();
    EXPECT_EQ(g.residentSteps, 1u) << "nothing else stays beside an over-budget step";
    EXPECT_GT(coverage(picture(steps[1])), 0.02);
    // Budget 0 is one step only, and not a warning.
    v.setGpuBudget(0);
    v.show(steps[0]);
    g = v.residency();
    EXPECT_EQ(g.residentSteps, 1u);
    EXPECT_EQ(g.overBudgetBytes, 0u);
}

TEST(GpuResidency, EvictionDeletesTheTextures) {
    const std::vector<cache::BakedStep> steps = sequence(3);
    const std::size_t one = largest(steps);
    VolumeRenderer& v = test::sharedGpu().volume();
    v.setGpuBudget(one * 3 + 4096);
    for (const cache::BakedStep& s : steps) v.show(s);
    const std::vector<unsigned> all = v.residentTextures();
    ASSERT_EQ(v.residency().residentSteps, 3u);
    ASSERT_EQ(all.size(), 6u);  // page table + density, per step (no gradient, no AO)
    for (const unsigned t : all) EXPECT_TRUE(glIsTexture(t)) << t;
    const GpuResidency before = v.residency();
    v.setGpuBudget(one);  // evicts now, down to the step drawn
    const std::vector<unsigned> kept = v.residentTextures();
    EXPECT_EQ(v.residency().residentSteps, 1u);
    EXPECT_EQ(kept.size(), 2u);
    std::size_t deleted = 0;
    for (const unsigned t : all) {
        if (std::find(kept.begin(), kept.end(), t) != kept.end()) continue;
        EXPECT_FALSE(glIsTexture(t)) << "texture " << t << " outlived its eviction";
        ++deleted;
    }
    EXPECT_EQ(deleted, 4u);
    EXPECT_EQ(v.residency().texturesDeleted - before.texturesDeleted, 4u);
    EXPECT_EQ(v.residency().evictions - before.evictions, 2u);
    EXPECT_GT(coverage(picture(steps[2])), 0.02) << "the step drawn stays";
}

TEST(GpuResidency, AnotherFormIsAnotherKeyAndTransientOrEmptyStepsAreNotKept) {
    VolumeRenderer& v = test::sharedGpu().volume();
    v.setGpuBudget(std::size_t(64) << 20);
    const cache::BakedStep compact = step(0), blocks = step(0, false);
    v.show(compact);
    const GpuResidency a = v.residency();
    EXPECT_TRUE(v.show(blocks)) << "the float form of the same step is other textures";
    EXPECT_FALSE(v.show(compact));
    EXPECT_GE(v.residency().residentSteps, 2u);
    // upload() (plume render's path) draws the step without keeping it once another is shown.
    const std::size_t kept = v.residency().residentSteps;
    v.upload(step(1));
    EXPECT_EQ(v.residency().residentSteps, kept + 1);
    EXPECT_FALSE(v.show(compact));
    EXPECT_EQ(v.residency().residentSteps, kept);
    EXPECT_EQ(v.residency().uploads, a.uploads + 2);
    // A step without a volume (the particle modes) uploads nothing and is not kept.
    cache::BakedStep none;
    none.meta.step = 9;
    EXPECT_FALSE(v.show(none));
    EXPECT_EQ(v.residency().uploads, a.uploads + 2);
    EXPECT_FALSE(v.show(compact));
    EXPECT_EQ(v.residency().residentSteps, kept);
}
