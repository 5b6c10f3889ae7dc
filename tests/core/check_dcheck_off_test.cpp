// SPDX-License-Identifier: MIT
// PLUME_DCHECK switched off (as in a release build, whatever this build's type): the checks
// are compiled (so they cannot rot) but never run, and their operands are not evaluated.
#include <gtest/gtest.h>

#define PLUME_DCHECK_IS_ON 0
#include "plume/Check.h"

TEST(DCheckOff, FailingDChecksDoNothingAndEvaluateNothing) {
    int evaluated = 0;
    EXPECT_NO_THROW(PLUME_DCHECK(++evaluated < 0));
    EXPECT_NO_THROW(PLUME_DCHECK_EQ(++evaluated, 100));
    EXPECT_NO_THROW(PLUME_DCHECK_NE(++evaluated, evaluated));
    EXPECT_NO_THROW(PLUME_DCHECK_LT(++evaluated, -1));
    EXPECT_NO_THROW(PLUME_DCHECK_LE(++evaluated, -1));
    EXPECT_NO_THROW(PLUME_DCHECK_GT(++evaluated, 1000));
    EXPECT_NO_THROW(PLUME_DCHECK_GE(++evaluated, 1000));
    EXPECT_EQ(evaluated, 0);
}

TEST(DCheckOff, ChecksStayOn) {
    EXPECT_THROW(PLUME_CHECK_EQ(1, 2), plume::CheckFailure);
}
