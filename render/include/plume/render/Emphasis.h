// SPDX-License-Identifier: MIT
// The range of emphasis, eq. 3 of the first paper: opacity of a sample from its normalised
// density rho in [0, 1]. The same formula runs in the shader (emphasisAlpha in shaders/volume.frag,
// and the pre-integration table of render/src/VolumeTransfer.cpp); this is the
// double-precision reference the tests hold both to.
#pragma once

namespace plume::render {

struct EmphasisRange {
    double rhoMin = 0.0;  ///< in [0, 1]; 0 and rhoMax = 1 turn the range off (alpha = rho * alpha1)
    double rhoMax = 1.0;
    double alpha1 = 0.5;   ///< opacity multiplier inside the range
    double alpha2 = 0.05;  ///< opacity multiplier far outside it
};

/// Eq. 3, with the continuous limits where it divides by zero (rhoMin = 0, rhoMax = 1) and
/// rho clamped to [0, 1]; NaN gives 0. Always finite and in [0, 1] for alpha1, alpha2 in [0, 1].
double emphasisAlpha(double rho, const EmphasisRange& range) noexcept;

/// Opacity of a sample taken with step `step` when `alpha` is meant for step `reference`:
/// 1 - (1 - alpha)^(step / reference), so that refining the ray step converges instead of
/// darkening the picture.
double correctOpacity(double alpha, double step, double reference) noexcept;

}  // namespace plume::render
