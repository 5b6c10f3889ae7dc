// SPDX-License-Identifier: MIT
// The normalisation reference: colours must not jump between steps while playing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "plume/cache/DensityReference.h"

using plume::cache::DensityReference;

TEST(DensityReference, IsOneAndFiniteBeforeAnythingIsKnown) {
    DensityReference r;
    EXPECT_EQ(r.value(), 1.0);
    EXPECT_EQ(r.source(), DensityReference::Source::None);
    r.noteStep(0.0);  // an empty step
    r.noteStep(std::numeric_limits<double>::quiet_NaN());
    r.noteStep(-3.0);
    EXPECT_EQ(r.value(), 1.0);
    EXPECT_EQ(DensityReference::normalise(0.0f, r.value()), 0.0f);
}

TEST(DensityReference, ColoursDoNotJumpWhilePlaying) {
    // A playback where each newly baked step is denser than the last: the reference in use,
    // and so the colour of a fixed raw density, stays the same at every step until the pause.
    DensityReference r;
    r.noteStep(10.0);  // the first step shown, before play
    r.setPlaying(true);
    const float probe = 5.0f;
    const float colour = DensityReference::normalise(probe, r.value());
    for (int step = 1; step < 50; ++step) {
        r.noteStep(10.0 + step);
        EXPECT_EQ(DensityReference::normalise(probe, r.value()), colour) << "step " << step;
    }
    EXPECT_EQ(r.pending(), 59.0);
    r.setPlaying(false);  // pause: what arrived meanwhile is applied
    EXPECT_EQ(r.value(), 59.0);
    EXPECT_EQ(r.source(), DensityReference::Source::SeenSoFar);
}

TEST(DensityReference, TheFirstValueIsTakenEvenWhilePlaying) {
    DensityReference r;
    r.setPlaying(true);
    r.noteStep(4.0);
    EXPECT_EQ(r.value(), 4.0);
    r.noteStep(8.0);
    EXPECT_EQ(r.value(), 4.0);
    r.refresh();  // the user asks
    EXPECT_EQ(r.value(), 8.0);
}

TEST(DensityReference, AllStepsBeatsSeenAndTheUserBeatsBoth) {
    DensityReference r;
    r.noteStep(3.0);
    r.setAllSteps(7.0);
    EXPECT_EQ(r.value(), 7.0);
    EXPECT_EQ(r.source(), DensityReference::Source::AllSteps);
    r.noteStep(9.0);  // cannot exceed the all-steps maximum in practice; it does not override it
    EXPECT_EQ(r.value(), 7.0);
    r.setPlaying(true);
    r.setUser(2.0);  // the user's value applies at once, also while playing
    EXPECT_EQ(r.value(), 2.0);
    EXPECT_EQ(r.source(), DensityReference::Source::User);
    r.setUser(std::nullopt);
    EXPECT_EQ(r.value(), 7.0);
    r.setUser(0.0);  // not usable: back to automatic
    EXPECT_EQ(r.value(), 7.0);
}

TEST(DensityReference, NormaliseClampsAndStaysFinite) {
    EXPECT_EQ(DensityReference::normalise(2.0f, 1.0), 1.0f);
    EXPECT_EQ(DensityReference::normalise(0.5f, 1.0), 0.5f);
    EXPECT_EQ(DensityReference::normalise(-1.0f, 1.0), 0.0f);
    EXPECT_EQ(DensityReference::normalise(std::numeric_limits<float>::quiet_NaN(), 1.0), 0.0f);
    EXPECT_EQ(DensityReference::normalise(std::numeric_limits<float>::infinity(), 1.0), 1.0f);
    EXPECT_EQ(DensityReference::normalise(1.0f, 0.0), 0.0f);
    EXPECT_EQ(DensityReference::normalise(1e-30f, 1e-30), 1.0f);
}
