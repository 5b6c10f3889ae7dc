// SPDX-License-Identifier: MIT
// PLUME_DCHECK switched on (as in a debug build, whatever this build's type): it is
// PLUME_CHECK, message and all.
#include <gtest/gtest.h>

#include <string>

#define PLUME_DCHECK_IS_ON 1
#include "plume/Check.h"

TEST(DCheckOn, AFailingDCheckThrowsWithBothValues) {
    const int a = 3, b = 4;
    try {
        PLUME_DCHECK_EQ(a + 1, b);  // holds
        PLUME_DCHECK_LT(a * 2, b);
        FAIL() << "no CheckFailure";
    } catch (const plume::CheckFailure& e) {
        const std::string m = e.what();
        EXPECT_NE(
            m.find("check failed: a * 2 < b (6 vs 4) at tests/core/check_dcheck_on_test.cpp:"),
            std::string::npos)
            << m;
    }
    EXPECT_THROW(PLUME_DCHECK(a > b), plume::CheckFailure);
    EXPECT_NO_THROW(PLUME_DCHECK(a < b));
}
