// SPDX-License-Identifier: MIT
#include "plume/cache/DensityReference.h"

#include <algorithm>
#include <cmath>

namespace plume::cache {

namespace {
bool usable(double v) {
    return v > 0 && std::isfinite(v);
}
}  // namespace

void DensityReference::setUser(std::optional<double> value) {
    mUser = value && usable(*value) ? value : std::nullopt;
    refresh();  // the user asked for it: no waiting for a pause
}

void DensityReference::setAllSteps(double maxDensity) {
    if (usable(maxDensity)) mAllSteps = maxDensity;
    update();
}

void DensityReference::noteStep(double maxDensity) {
    if (usable(maxDensity)) mSeen = std::max(mSeen, maxDensity);
    update();
}

void DensityReference::setPlaying(bool playing) {
    mPlaying = playing;
    update();
}

void DensityReference::refresh() {
    mInUse = bestValue();
    mInUseSource = bestSource();
}

void DensityReference::update() {
    // Nothing in use yet: the first value known is taken even while playing.
    if (!mPlaying || mInUseSource == Source::None) refresh();
}

DensityReference::Source DensityReference::bestSource() const noexcept {
    if (mUser) return Source::User;
    if (mAllSteps) return Source::AllSteps;
    if (mSeen > 0) return Source::SeenSoFar;
    return Source::None;
}

double DensityReference::bestValue() const noexcept {
    if (mUser) return *mUser;
    if (mAllSteps) return *mAllSteps;
    return mSeen;
}

double DensityReference::value() const noexcept {
    return usable(mInUse) ? mInUse : 1.0;
}

double DensityReference::pending() const noexcept {
    const double v = bestValue();
    return usable(v) ? v : 1.0;
}

float DensityReference::normalise(float rho, double reference) noexcept {
    if (!(reference > 0) || !(rho > 0)) return 0.0f;  // also NaN
    return float(std::min(1.0, double(rho) / reference));
}

const char* sourceName(DensityReference::Source s) noexcept {
    switch (s) {
        case DensityReference::Source::User:
            return "user";
        case DensityReference::Source::AllSteps:
            return "all steps";
        case DensityReference::Source::SeenSoFar:
            return "steps baked so far";
        case DensityReference::Source::None:
            break;
    }
    return "none";
}

}  // namespace plume::cache
