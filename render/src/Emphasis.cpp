// SPDX-License-Identifier: MIT
#include "plume/render/Emphasis.h"

#include <algorithm>
#include <cmath>

namespace plume::render {

double emphasisAlpha(double rho, const EmphasisRange& e) noexcept {
    if (!(rho > 0)) return 0.0;  // also NaN
    rho = std::min(rho, 1.0);
    const double lo = std::clamp(e.rhoMin, 0.0, 1.0), hi = std::clamp(e.rhoMax, lo, 1.0);
    double a;
    if (rho > lo && rho < hi) {
        a = rho * e.alpha1;
    } else if (rho <= lo) {
        // rho <= rhoMin with rhoMin > 0 here (rho > 0): no division by zero.
        const double t = rho / lo;
        a = rho * ((1 - t) * e.alpha2 + t * e.alpha1);
    } else if (hi < 1.0) {
        const double t = (rho - hi) / (1 - hi);
        a = rho * ((1 - t) * e.alpha1 + t * e.alpha2);
    } else {
        a = rho * e.alpha1;  // rhoMax = 1: the limit t -> 0 at rho = 1
    }
    return std::clamp(a, 0.0, 1.0);
}

double correctOpacity(double alpha, double step, double reference) noexcept {
    alpha = std::clamp(alpha, 0.0, 1.0);
    if (!(reference > 0) || !(step > 0)) return alpha;
    if (alpha >= 1.0) return 1.0;
    return 1.0 - std::pow(1.0 - alpha, step / reference);
}

}  // namespace plume::render
