// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "plume/ProcessMemory.h"

TEST(ProcessMemory, PeakCoversNowAndGrowsWithTouchedPages) {
    const std::size_t now = plume::residentBytes(), peak = plume::peakResidentBytes();
    if (now == 0) GTEST_SKIP() << "no /proc/self/status";
    EXPECT_GE(peak, now);
    constexpr std::size_t kBytes = std::size_t(64) << 20;
    const auto block = std::make_unique<unsigned char[]>(kBytes);
    std::memset(block.get(), 1, kBytes);  // touched: resident
    // A page may be shared or swapped out; most of 64 MiB just written is resident.
    EXPECT_GE(plume::residentBytes(), now + kBytes / 2);
    EXPECT_GE(plume::peakResidentBytes(), plume::residentBytes());
    EXPECT_EQ(block[kBytes - 1], 1);
}

TEST(ProcessMemory, ResetBringsThePeakDownToNow) {
    if (plume::residentBytes() == 0) GTEST_SKIP() << "no /proc/self/status";
    {
        constexpr std::size_t kBytes = std::size_t(96) << 20;
        const auto block = std::make_unique<unsigned char[]>(kBytes);
        std::memset(block.get(), 1, kBytes);
        EXPECT_EQ(block[kBytes / 2], 1);
    }
    const std::size_t high = plume::peakResidentBytes();
    if (!plume::resetPeakResident()) GTEST_SKIP() << "/proc/self/clear_refs is not writable here";
    const std::size_t after = plume::peakResidentBytes();
    EXPECT_LE(after, high);
    EXPECT_GE(after, plume::residentBytes() / 2);  // about the resident set, not zero
}
