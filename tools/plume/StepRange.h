// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <string>

namespace plume::cli {

/// `--steps` as the commands take it: "i", "a:b" (both included), "a:" (to the last), ":b".
struct StepRange {
    std::size_t first = 0, last = 0;  ///< inclusive
    std::size_t size() const noexcept { return last - first + 1; }
};

/// Parses `text` against a sequence of `stepCount` steps (an empty text is every step).
/// Throws plume::Error naming `flag`, the range and the valid steps.
StepRange parseStepRange(const std::string& text, std::size_t stepCount,
                         const std::string& flag = "--steps");

}  // namespace plume::cli
