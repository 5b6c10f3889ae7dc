// SPDX-License-Identifier: MIT
// The box holding most of a step's particles: what the radius rule, the grid frame, the grid
// estimate and `plume info` use beside the full bounds, which one runaway particle can stretch
// by orders of magnitude (one particle at 1e6 among 200 in the unit cube made r = 1.27e6).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "plume/ingest/Types.h"

namespace plume::ingest {

struct ParticleStep;

/// The robust extent of one step's positions.
///
/// Per axis, the 0.5 % and 99.5 % quantiles of an evenly strided sample (at most kSample
/// positions) give the core; the fence is the core widened by its own width on each side
/// (Tukey's fence at a wide factor: a Gaussian cloud's core is +-2.6 sigma, its fence +-7.7
/// sigma, beyond what 1e9 particles reach). `box` is the bounds of the particles inside the
/// fence on every axis, so it equals `full` when nothing lies beyond it. An axis whose core has
/// no width (all but a few particles on one plane) has no fence: nothing is an outlier along
/// it. Fewer than 200 particles have no fence either: too few to call any of them an outlier.
struct Extent {
    static constexpr std::size_t kSample = std::size_t(1) << 16;
    static constexpr std::size_t kMinForFence = 200;
    static constexpr std::size_t kNamed = 5;
    static constexpr double kQuantile = 0.005;

    Bounds full;               ///< every kept position
    Bounds box;                ///< the positions inside the fence
    std::size_t count = 0;     ///< particles of the step
    std::size_t outliers = 0;  ///< particles beyond the fence
    /// The ids (the file's, or row indices) of the first kNamed outliers, in step order.
    std::vector<std::int64_t> outlierIds;
    bool idsFromFile = false;  ///< false: outlierIds are row indices

    /// How far the full bounds reach beyond `box` (the largest of the six gaps; 0 without
    /// outliers).
    double reach() const noexcept;
    /// "1 particle of 200 (id 199, or row 199 without ids) lies outside the box holding the others,
    /// up to 1e+06 beyond it; ...": empty without outliers. `what` says what uses the box instead
    /// ("the radius rule and the grid frame").
    std::string warning(const std::string& what) const;
};

/// The robust extent of `step`: O(N) in two passes over the offsets plus a partial sort of
/// the sample (1e7 particles: tens of ms). An empty step gives empty boxes.
Extent robustExtent(const ParticleStep& step);

/// The fence robustExtent draws from its strided sample (one vector per axis, reordered in
/// place): per axis [lo, hi] in offsets, (-inf, inf) where the core has no width. False when no
/// axis has a fence (then nothing is an outlier).
bool extentFence(std::array<std::vector<double>, 3>& sample, std::array<double, 3>& lo,
                 std::array<double, 3>& hi);

/// robustExtent's pass over the offsets, chunk by chunk (a streamed step: Dataset.cpp).
struct ExtentScan {
    std::array<double, 3> lo{}, hi{};    ///< the fence (extentFence)
    Bounds inliers, all;                 ///< in offsets
    std::vector<std::int64_t> outliers;  ///< positions in the step of the first Extent::kNamed
    std::size_t outlierCount = 0;
    /// Offsets of the step's particles first, first + 1, ... (xyz triples).
    void add(std::span<const float> offsets, std::size_t first);
    /// Sets e.outliers and e.box (e.full set before) from what add() saw.
    void finish(Extent& e, const glm::dvec3& origin) const;
};

/// "[0, 1] x [0, 1] x [0, 1]" (6 significant digits), "(empty)".
std::string boundsText(const Bounds& b);

}  // namespace plume::ingest
