// SPDX-License-Identifier: MIT
// What the reference-image tests share: llvmpipe pinned before the first context, and the
// baseline comparison. Metric: PSNR over RGB >= 35 dB and at most 1 % of pixels off by more than
// 8 levels (llvmpipe renders the baselines; another driver filters slightly differently). A
// missing baseline is written from this run and the test fails, so that someone looks at it first.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include "plume/cache/BakedStep.h"
#include "plume/kernels/Kde.h"
#include "plume/render/Headless.h"
#include "plume/render/Image.h"

namespace plume::test {

/// The checkout (for tests/baselines) and the test data (tests/data): the paths this build was
/// configured with, unless $PLUME_SOURCE_DIR / $PLUME_TEST_DATA name others (a prebuilt test
/// binary carried to another machine, tools/gpu-check.sh).
inline std::filesystem::path sourceDir() {
    const char* v = std::getenv("PLUME_SOURCE_DIR");
    return v && *v ? std::filesystem::path(v) : std::filesystem::path(PLUME_SOURCE_DIR);
}
inline std::filesystem::path testData() {
    const char* v = std::getenv("PLUME_TEST_DATA");
    return v && *v ? std::filesystem::path(v) : std::filesystem::path(PLUME_TEST_DATA);
}

/// The baselines are llvmpipe's pictures: pin Mesa's software rasteriser (also on a machine with
/// a GPU). Values already set by the caller win. Call before the first context is made.
inline bool pinLlvmpipe() {
    ::setenv("EGL_PLATFORM", "surfaceless", 0);
    ::setenv("GALLIUM_DRIVER", "llvmpipe", 0);
    ::setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);
    return true;
}

/// The test process's headless renderer (llvmpipe pinned before it is made), current on return.
inline render::HeadlessRenderer& sharedGpu() {
    static const bool pinned = pinLlvmpipe();
    (void)pinned;
    static render::HeadlessRenderer r;
    r.makeCurrent();
    return r;
}

/// Gaussian clumps (`sigma`) centred at x = each of `centres`, each of `core` particles with
/// `halo` more in a wider Gaussian (`haloSigma`), baked with the gradient at radius r and voxel
/// r / 4: dense bricks beside faint ones, for the skipping tests.
inline cache::BakedStep clumpsStep(std::uint32_t seed, std::initializer_list<float> centres,
                                   int core, float sigma, int halo, float haloSigma, double r) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.0f, sigma), wide(0.0f, haloSigma);
    std::vector<float> xyz;
    for (const float cx : centres) {
        for (int i = 0; i < core; ++i) xyz.insert(xyz.end(), {cx + g(rng), g(rng), g(rng)});
        for (int i = 0; i < halo; ++i)
            xyz.insert(xyz.end(), {cx + wide(rng), wide(rng), wide(rng)});
    }
    cache::BakedStep s;
    const double h = r / 4;
    s.blocks = kernels::bakeBinned(xyz, {r, h, true});
    s.frame = {{0, 0, 0}, h};
    s.hasGradient = true;
    s.meta.maxDensity = s.blocks.maxDensity;
    return s;
}

/// Compares `img` with tests/baselines/NAME.png (see the metric above).
inline void expectBaseline(const std::string& name, const render::Image& img) {
    const std::filesystem::path base = sourceDir() / "tests/baselines" / (name + ".png");
    const std::filesystem::path got =
        std::filesystem::temp_directory_path() / ("plume-" + name + ".png");
    render::writePng(img, got);
    if (!std::filesystem::exists(base)) {
        render::writePng(img, base);
        FAIL() << "no baseline " << base
               << ": wrote this run's picture there; look at it, then commit it";
    }
    const render::ImageDifference d = render::compareImages(img, render::readPng(base), 8);
    EXPECT_GE(d.psnr, 35.0) << name << ": this run's picture is " << got;
    EXPECT_LE(d.fractionOver, 0.01) << name << ": this run's picture is " << got;
}

}  // namespace plume::test
