// SPDX-License-Identifier: MIT
// The density normalisation the renderer divides by (rho_hat = clamp(rho / reference, 0, 1),
// then eq. 3). Best known value first: a user-fixed one, else the maximum over all steps (from
// the cache index or a scan), else the maximum of the steps baked so far. While playing, the
// value in use is frozen so colours never jump between steps; news is applied when playback
// pauses or the user asks.
#pragma once
#include <optional>

namespace plume::cache {

class DensityReference {
  public:
    enum class Source { None, SeenSoFar, AllSteps, User };

    /// Fixes the reference (applied at once, also while playing); nullopt returns to automatic.
    void setUser(std::optional<double> value);
    /// The maximum over all steps became known.
    void setAllSteps(double maxDensity);
    /// A step with this maximum density became available.
    void noteStep(double maxDensity);
    /// Playing freezes the value in use; pausing applies what arrived meanwhile.
    void setPlaying(bool playing);
    /// Applies the best known value now (the user's "update normalisation").
    void refresh();

    /// The divisor in use: always finite and > 0 (1 before anything is known, so that an
    /// empty step renders as empty rather than dividing by zero).
    double value() const noexcept;
    Source source() const noexcept { return mInUseSource; }
    /// The value that refresh() or a pause would apply.
    double pending() const noexcept;
    bool playing() const noexcept { return mPlaying; }

    /// rho / reference clamped to [0, 1]; 0 for NaN or a non-positive reference.
    static float normalise(float rho, double reference) noexcept;

  private:
    void update();
    Source bestSource() const noexcept;
    double bestValue() const noexcept;

    std::optional<double> mUser, mAllSteps;
    double mSeen = 0;
    bool mPlaying = false;
    double mInUse = 0;
    Source mInUseSource = Source::None;
};

const char* sourceName(DensityReference::Source s) noexcept;

}  // namespace plume::cache
