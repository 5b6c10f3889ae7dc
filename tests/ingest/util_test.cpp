// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "Util.h"
#include "plume/Error.h"
#include "plume/ingest/Dataset.h"

using namespace plume::ingest;

TEST(Util, NaturalOrder) {
    EXPECT_TRUE(util::naturalLess("step2", "step10"));
    EXPECT_FALSE(util::naturalLess("step10", "step2"));
    EXPECT_TRUE(util::naturalLess("a", "b"));
    EXPECT_TRUE(util::naturalLess("f1", "f01"));
    EXPECT_FALSE(util::naturalLess("x", "x"));
    EXPECT_TRUE(util::naturalLess("s99999999999999999999998", "s99999999999999999999999"));
}

TEST(Util, WarningsMergeByKind) {
    util::WarningLog log;
    log.add("a", "first a");
    log.add("b", "only b");
    log.add("a", "second a");
    log.add("a", "third a");
    EXPECT_EQ(log.lines(), (std::vector<std::string>{"first a (and 2 more like it)", "only b"}));
}
