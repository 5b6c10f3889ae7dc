// SPDX-License-Identifier: MIT
#include "StepRange.h"

#include <charconv>

#include "plume/Error.h"

namespace plume::cli {

namespace {

bool parseIndex(const std::string& s, std::size_t& out) {
    if (s.empty()) return false;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

StepRange parseStepRange(const std::string& text, std::size_t stepCount, const std::string& flag) {
    if (stepCount == 0) throw plume::Error("the sequence has no steps");
    const std::string valid = " (steps are 0.." + std::to_string(stepCount - 1) + ")";
    StepRange r{0, stepCount - 1};
    if (text.empty()) return r;
    const auto colon = text.find(':');
    bool ok = true;
    if (colon == std::string::npos) {
        ok = parseIndex(text, r.first);
        r.last = r.first;
    } else {
        const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
        if (!a.empty()) ok = parseIndex(a, r.first);
        if (ok && !b.empty()) ok = parseIndex(b, r.last);
    }
    if (!ok)
        throw plume::UsageError(flag + " '" + text + "': expected " +
                                (flag == "--step" ? "a step number" : "i, a:b, a: or :b") + valid);
    if (r.first > r.last || r.last >= stepCount)
        throw plume::Error(flag + " '" + text + "' is outside the sequence" + valid);
    return r;
}

}  // namespace plume::cli
