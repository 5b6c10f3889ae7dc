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

TEST(Util, ByteSizes) {
    EXPECT_EQ(parseByteSize("512MiB"), 512u << 20);
    EXPECT_EQ(parseByteSize("2GiB"), std::size_t(2) << 30);
    EXPECT_EQ(parseByteSize("1e9"), 1000000000u);
    EXPECT_EQ(parseByteSize("3 KB"), 3000u);
    EXPECT_THROW(parseByteSize("lots"), plume::Error);
    EXPECT_THROW(parseByteSize("5 parsecs"), plume::Error);
    EXPECT_THROW(parseByteSize("-1"), plume::Error);
    EXPECT_EQ(formatBytes(1536), "1.50 KiB");
}

TEST(Util, WarningsMergeByKind) {
    util::WarningLog log;
    log.add("a", "first a");
    log.add("b", "only b");
    log.add("a", "second a");
    log.add("a", "third a");
    EXPECT_EQ(log.lines(), (std::vector<std::string>{"first a (and 2 more like it)", "only b"}));
}
