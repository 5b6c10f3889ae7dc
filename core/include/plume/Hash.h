// SPDX-License-Identifier: MIT
// 64-bit FNV-1a: cache keys, file checksums and source fingerprints all use this one hash
// (tests/core/hash_test.cpp pins its values: files on disk carry them).
#pragma once
#include <cinttypes>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace plume {

/// Plume's offset basis: the published one (kFnvOffsetPublished, 14695981039346656037) with
/// its last digit lost when first typed. Any basis serves FNV equally well, and every cache key,
/// checksum and source fingerprint on disk was made with this one, so it stays.
inline constexpr std::uint64_t kFnvOffset = 1469598103934665603ull;
/// The published 64-bit offset basis, for files that were written with it (the OpenCL program
/// cache, the SPH demo's cache): fnv1a(data, n, kFnvOffsetPublished) is standard FNV-1a.
inline constexpr std::uint64_t kFnvOffsetPublished = 0xcbf29ce484222325ull;
inline constexpr std::uint64_t kFnvPrime = 1099511628211ull;

/// Continues hash `h` over `n` bytes.
inline std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = kFnvOffset) noexcept {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * kFnvPrime;
    return h;
}
/// The same over the bytes of `s`.
inline std::uint64_t fnv1a(std::string_view s, std::uint64_t h = kFnvOffset) noexcept {
    return fnv1a(s.data(), s.size(), h);
}

/// FNV-1a's step on 64-bit words in four interleaved lanes (xor, multiply by the prime), folded
/// with fnv1a at the end: ~8x the byte-wise speed. Each step is a bijection of the lane's state,
/// so any change to one word changes that lane's result. For checksums of large buffers, not
/// for keys that must match byte-wise FNV-1a.
class WordHash {
  public:
    void add(const std::uint64_t* w, std::size_t n) noexcept {
        // Bounds computed once: with `i + 4 <= n` as the test GCC could not bound the tail loop
        // after inlining a constant n and warned (-Waggressive-loop-optimizations).
        const std::size_t whole = n - n % 4;
        for (std::size_t i = 0; i < whole; i += 4)
            for (std::size_t l = 0; l < 4; ++l) mLane[l] = (mLane[l] ^ w[i + l]) * kFnvPrime;
        for (std::size_t i = whole; i < n; ++i) mLane[0] = (mLane[0] ^ w[i]) * kFnvPrime;
    }
    void add(std::uint64_t w) noexcept { add(&w, 1); }
    std::uint64_t value() const noexcept { return fnv1a(mLane, sizeof mLane); }

  private:
    std::uint64_t mLane[4] = {kFnvOffset, kFnvOffset ^ 1, kFnvOffset ^ 2, kFnvOffset ^ 3};
};

/// 16 lower-case hex digits.
inline std::string hex16(std::uint64_t v) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
    return buf;
}

}  // namespace plume
