// SPDX-License-Identifier: MIT
// The one hash. Cache entries on disk carry these values, so they may never change: the
// expected numbers are computed by independent loops here, not by the header.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "plume/Hash.h"

namespace {

std::uint64_t byteFnv(const std::string& s) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
}

/// WordHash as first written (four lanes over whole groups of four, the rest into lane 0).
std::uint64_t wordHashReference(const std::vector<std::uint64_t>& w) {
    std::uint64_t lane[4] = {1469598103934665603ull, 1469598103934665603ull ^ 1,
                             1469598103934665603ull ^ 2, 1469598103934665603ull ^ 3};
    std::size_t i = 0;
    for (; i + 4 <= w.size(); i += 4)
        for (std::size_t l = 0; l < 4; ++l) lane[l] = (lane[l] ^ w[i + l]) * 1099511628211ull;
    for (; i < w.size(); ++i) lane[0] = (lane[0] ^ w[i]) * 1099511628211ull;
    std::uint64_t h = 1469598103934665603ull;
    const auto* p = reinterpret_cast<const unsigned char*>(lane);
    for (std::size_t b = 0; b < sizeof lane; ++b) h = (h ^ p[b]) * 1099511628211ull;
    return h;
}

}  // namespace

TEST(Hash, Fnv1aIsTheStandardOneAndKeepsPlumesBasis) {
    // With the published basis, the published test vectors.
    EXPECT_EQ(plume::fnv1a("", 0, plume::kFnvOffsetPublished), 0xcbf29ce484222325ull);
    EXPECT_EQ(plume::fnv1a("a", 1, plume::kFnvOffsetPublished), 0xaf63dc4c8601ec8cull);
    EXPECT_EQ(plume::fnv1a(std::string_view("foobar"), plume::kFnvOffsetPublished),
              0x85944171f73967e8ull);
    // Plume's own basis (what every key on disk was made with) is the default.
    EXPECT_EQ(plume::fnv1a("", 0), 1469598103934665603ull);
    const std::string s = "src-key|step 12";
    EXPECT_EQ(plume::fnv1a(std::string_view(s)), byteFnv(s));
    // Continued hashing equals hashing the concatenation.
    EXPECT_EQ(plume::fnv1a(std::string_view("step 12"), plume::fnv1a(std::string_view("src-key|"))),
              byteFnv(s));
}

TEST(Hash, WordHashKeepsItsValuesForEveryLength) {
    for (std::size_t n = 0; n <= 13; ++n) {
        std::vector<std::uint64_t> w(n);
        for (std::size_t i = 0; i < n; ++i) w[i] = 0x9e3779b97f4a7c15ull * (i + 1);
        plume::WordHash h;
        h.add(w.data(), w.size());
        EXPECT_EQ(h.value(), wordHashReference(w)) << n << " words";
    }
}

TEST(Hash, Hex16) {
    EXPECT_EQ(plume::hex16(0x1234abcdull), "000000001234abcd");
}
