// SPDX-License-Identifier: MIT
// PLUME_CHECK in this build, and PLUME_DCHECK as this build has it (off under NDEBUG, which
// the default RelWithDebInfo build defines). check_dcheck_on_test.cpp and
// check_dcheck_off_test.cpp pin each state whatever the build type.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "plume/Check.h"
#include "plume/Error.h"

namespace {

/// The message of the CheckFailure that `f` throws ("" when it throws none).
template <class F>
std::string failure(F&& f) {
    try {
        f();
    } catch (const plume::CheckFailure& e) {
        return e.what();
    }
    return "";
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

}  // namespace

TEST(Check, PassingChecksDoNothing) {
    const std::vector<int> v(3);
    EXPECT_NO_THROW(PLUME_CHECK(!v.empty()));
    EXPECT_NO_THROW(PLUME_CHECK_EQ(v.size(), 3));
    EXPECT_NO_THROW(PLUME_CHECK_NE(v.size(), 4u));
    EXPECT_NO_THROW(PLUME_CHECK_LT(0.5, 1.0));
    EXPECT_NO_THROW(PLUME_CHECK_LE(v.size(), 3));
    EXPECT_NO_THROW(PLUME_CHECK_GT(std::string("b"), std::string("a")));
    EXPECT_NO_THROW(PLUME_CHECK_GE(v.size(), 0));
}

TEST(Check, AFailureNamesTheExpressionBothValuesAndWhere) {
    const std::vector<int> v(7);
    const std::size_t n = 3;
    const std::string m = failure([&] { PLUME_CHECK_EQ(v.size(), 3 * n); });
    EXPECT_TRUE(contains(m, "check failed: v.size() == 3 * n (7 vs 9)")) << m;
    EXPECT_TRUE(contains(m, "tests/core/check_test.cpp:")) << m;
    EXPECT_FALSE(contains(m, "../")) << m;  // the path in the tree, not from the build folder
    const std::string plain = failure([&] { PLUME_CHECK(v.empty()); });
    EXPECT_TRUE(contains(plain, "check failed: v.empty() at tests/core/check_test.cpp:")) << plain;
}

TEST(Check, EachComparisonFailsTheWayItSays) {
    EXPECT_TRUE(contains(failure([] { PLUME_CHECK_NE(2, 2); }), "2 != 2 (2 vs 2)"));
    EXPECT_TRUE(contains(failure([] { PLUME_CHECK_LT(5, 5); }), "5 < 5 (5 vs 5)"));
    EXPECT_TRUE(contains(failure([] { PLUME_CHECK_LE(6, 5); }), "6 <= 5 (6 vs 5)"));
    EXPECT_TRUE(contains(failure([] { PLUME_CHECK_GT(4, 5); }), "4 > 5 (4 vs 5)"));
    EXPECT_TRUE(contains(failure([] { PLUME_CHECK_GE(4, 5); }), "4 >= 5 (4 vs 5)"));
}

TEST(Check, ValuesPrintAsNumbersStringsAndPointers) {
    EXPECT_TRUE(contains(failure([] { PLUME_CHECK_EQ(0.1, 0.25); }), "(0.1 vs 0.25)"));
    EXPECT_TRUE(contains(failure([] { PLUME_CHECK_EQ(1.5f, 2.0f); }), "(1.5 vs 2)"));
    EXPECT_TRUE(
        contains(failure([] { PLUME_CHECK_EQ(std::int64_t(-3), std::int64_t(4)); }), "(-3 vs 4)"));
    EXPECT_TRUE(contains(failure([] { PLUME_CHECK_EQ(std::string("density"), "gradient"); }),
                         "(\"density\" vs \"gradient\")"));
    EXPECT_TRUE(contains(failure([] { PLUME_CHECK_EQ(true, false); }), "(true vs false)"));
    const int* none = nullptr;
    int x = 0;
    EXPECT_TRUE(contains(failure([&] { PLUME_CHECK_EQ(&x, none); }), "vs nullptr)"));
    enum class Kind { A = 2, B = 5 };
    EXPECT_TRUE(contains(failure([] { PLUME_CHECK_EQ(Kind::A, Kind::B); }), "(2 vs 5)"));
}

TEST(Check, MixedSignsCompareAsNumbers) {
    // With the built-in operators -1 < 3u is false (-1 becomes 2^32 - 1); as numbers it holds.
    EXPECT_NO_THROW(PLUME_CHECK_LT(-1, 3u));
    EXPECT_NO_THROW(PLUME_CHECK_NE(-1, std::size_t(-1)));
    EXPECT_TRUE(contains(failure([] { PLUME_CHECK_GE(-1, std::size_t(0)); }), "(-1 vs 0)"));
}

TEST(Check, OperandsAreEvaluatedOnce) {
    int calls = 0;
    auto next = [&calls] { return ++calls; };
    PLUME_CHECK_EQ(next(), 1);
    EXPECT_EQ(calls, 1);
    (void)failure([&] { PLUME_CHECK_EQ(next(), 7); });
    EXPECT_EQ(calls, 2);
}

TEST(Check, AFailureIsABugNotAPlumeError) {
    // Code that recovers from bad input catches plume::Error; a failed check must get past it.
    bool caughtAsInput = false, caughtAsBug = false;
    try {
        try {
            PLUME_CHECK_EQ(1, 2);
        } catch (const plume::Error&) {
            caughtAsInput = true;
        }
    } catch (const std::logic_error&) {
        caughtAsBug = true;
    }
    EXPECT_FALSE(caughtAsInput);
    EXPECT_TRUE(caughtAsBug);
}

TEST(Check, DCheckFollowsNdebug) {
#ifdef NDEBUG
    EXPECT_EQ(PLUME_DCHECK_IS_ON, 0);
    int evaluated = 0;
    PLUME_DCHECK(++evaluated == 100);
    PLUME_DCHECK_EQ(++evaluated, 100);
    EXPECT_EQ(evaluated, 0);
#else
    EXPECT_EQ(PLUME_DCHECK_IS_ON, 1);
    EXPECT_THROW(PLUME_DCHECK_EQ(1, 2), plume::CheckFailure);
#endif
}
