// SPDX-License-Identifier: MIT
// Private to ingest: name matching, natural sort, merged warnings, fingerprints.
#pragma once
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "plume/Hash.h"

namespace plume::ingest::util {

std::string lower(std::string_view s);
bool iequals(std::string_view a, std::string_view b);
/// "step2" < "step10": digit runs compare as numbers.
bool naturalLess(std::string_view a, std::string_view b);
/// Parses a non-empty run of decimal digits; false on anything else or overflow.
bool parseIndex(std::string_view digits, std::uint64_t& out);

/// Text from a file made safe to show and to put in JSON: valid UTF-8 is kept, control
/// characters and bytes that are not UTF-8 become `\xNN`, and beyond `maxBytes` the text is
/// cut (at a character) and ends in "...".
std::string shown(std::string_view text, std::size_t maxBytes = 1024);
/// Longest message text built from file content (names, strings) that readers emit.
inline constexpr std::size_t kMaxMessageBytes = 2048;

/// Collects repeated warnings as one line per kind with a count ("... (in 37 steps)").
class WarningLog {
  public:
    /// `kind` groups messages; the first message of a kind is the one shown.
    void add(const std::string& kind, std::string message);
    std::vector<std::string> lines() const;

  private:
    struct Entry {
        std::string first;
        std::size_t count = 0;
    };
    std::vector<std::string> mOrder;
    std::map<std::string, Entry> mEntries;
};

/// 64-bit FNV-1a, streamed.
class Fingerprint {
  public:
    void add(std::string_view s);
    std::string hex() const;

  private:
    std::uint64_t mHash = kFnvOffset;
};

}  // namespace plume::ingest::util
