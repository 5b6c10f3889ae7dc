// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "plume/Bytes.h"
#include "plume/Error.h"

using plume::formatBytes;
using plume::parseByteSize;

TEST(Bytes, Parse) {
    EXPECT_EQ(parseByteSize("512MiB"), 512u << 20);
    EXPECT_EQ(parseByteSize("2GiB"), std::size_t(2) << 30);
    EXPECT_EQ(parseByteSize("1e9"), 1000000000u);
    EXPECT_EQ(parseByteSize("3 KB"), 3000u);
    EXPECT_EQ(parseByteSize("4K"), 4096u);
    EXPECT_EQ(parseByteSize("0"), 0u);
    EXPECT_THROW(parseByteSize("lots"), plume::UsageError);
    EXPECT_THROW(parseByteSize("5 parsecs"), plume::UsageError);
    EXPECT_THROW(parseByteSize("-1"), plume::UsageError);
    EXPECT_THROW(parseByteSize("1e30"), plume::UsageError);
    EXPECT_THROW(parseByteSize("nan"), plume::UsageError);
}

TEST(Bytes, Format) {
    EXPECT_EQ(formatBytes(0), "0 B");
    EXPECT_EQ(formatBytes(1023), "1023 B");
    EXPECT_EQ(formatBytes(1536), "1.50 KiB");
    EXPECT_EQ(formatBytes(64.0 * 1024 * 1024), "64.00 MiB");
    EXPECT_EQ(formatBytes(1.5 * 1024 * 1024 * 1024), "1.50 GiB");
    EXPECT_EQ(formatBytes(3.0 * 1024 * 1024 * 1024 * 1024 * 1024 * 1024), "3.00 EiB");
    EXPECT_EQ(formatBytes(1e25), "8.67e+06 EiB");  // past the last unit: still readable
    EXPECT_EQ(plume::formatMiB(1.5 * 1024 * 1024), "1.5");
    EXPECT_DOUBLE_EQ(plume::toMiB(3.0 * 1024 * 1024), 3.0);
}

TEST(Bytes, FormatReadsBackWithinItsRounding) {
    for (const char* text : {"1KiB", "7.25MiB", "3GiB", "2TiB"}) {
        const double bytes = double(parseByteSize(text));
        EXPECT_NEAR(double(parseByteSize(formatBytes(bytes))), bytes, bytes * 0.005) << text;
    }
}
