// SPDX-License-Identifier: MIT
// Why steps cannot be read, merged for one message: a series of 500 float16 steps is one
// reason with a count, not 500 lines.
#include <algorithm>
#include <cctype>
#include <map>

#include "Util.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"

namespace plume::ingest {

std::vector<std::string> mergedStepProblems(const Dataset& dataset) {
    struct Kind {
        std::size_t firstStep = 0, count = 0;
    };
    // Problems differ per step only in numbers (/Step#3/x, snap_003.hdf5): merged without them.
    std::map<std::string, Kind> kinds;
    std::vector<std::string> order;
    for (std::size_t i = 0; i < dataset.stepCount(); ++i) {
        const StepInfo& s = dataset.step(i);
        if (!s.problem) continue;
        std::string key;
        for (char c : *s.problem)
            if (!std::isdigit(static_cast<unsigned char>(c)) || key.empty() || key.back() != '#')
                key += std::isdigit(static_cast<unsigned char>(c)) ? '#' : c;
        auto [it, inserted] = kinds.try_emplace(key, Kind{i, 0});
        if (inserted) order.push_back(key);
        ++it->second.count;
    }
    std::vector<std::string> out;
    for (const std::string& key : order) {
        const Kind& k = kinds.at(key);
        const StepInfo& s = dataset.step(k.firstStep);
        std::string line =
            "step " + std::to_string(k.firstStep) + " (" + s.location + "): " + *s.problem;
        if (k.count > 1)
            line += " (and " + std::to_string(k.count - 1) + " more step" +
                    (k.count > 2 ? "s" : "") + " like it)";
        out.push_back(util::shown(line, util::kMaxMessageBytes));  // locations are file names
    }
    return out;
}

void requireReadableStep(const Dataset& dataset) {
    const std::size_t n = dataset.stepCount();
    for (std::size_t i = 0; i < n; ++i)
        if (!dataset.step(i).problem) return;
    if (n == 0) throw IngestError(dataset.path().string(), "", std::nullopt, "holds no steps");
    // The first few kinds: a message, not a listing (plume info lists every step).
    constexpr std::size_t kShown = 4;
    const std::vector<std::string> lines = mergedStepProblems(dataset);
    std::string reasons;
    for (std::size_t i = 0; i < lines.size() && i < kShown; ++i)
        reasons += (reasons.empty() ? "" : "; ") + lines[i];
    if (lines.size() > kShown)
        reasons += "; and " + std::to_string(lines.size() - kShown) +
                   " other kinds of problem (plume info lists every step)";
    throw IngestError(dataset.path().string(), "", std::nullopt,
                      "no step can be read (" + std::to_string(n) + " steps): " + reasons);
}

}  // namespace plume::ingest
