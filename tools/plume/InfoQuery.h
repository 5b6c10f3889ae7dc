// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "plume/ingest/Dataset.h"
#include "plume/ingest/Query.h"

namespace plume::cli {

struct InfoQueryArgs {
    std::string query;
    std::string steps;  ///< "i" or "a:b" (StepRange); empty: step 0
    bool follow = false;
    bool json = false;
    std::size_t limit = 20;  ///< rows printed per step (JSON lists all)
};

/// One match as the table prints it: "id 42  pos (x, y, z)  NAME value ...", a dropped row
/// (`dropped`: an index into step.dropped) marked "DROPPED (non-finite position)".
std::string matchText(const ingest::ParticleStep& step, std::size_t row, bool dropped);

/// The highlight mask (ingest::highlightMask) of `query` on step `step`, reading only the
/// attributes the query needs; `matches` gets the kept rows that match. Throws like evaluate().
std::vector<std::uint8_t> queryMask(const ingest::Dataset& ds, std::size_t step,
                                    const ingest::Query& query, std::size_t* matches = nullptr);

/// `plume info FILE --query EXPR`: prints the matches; returns the exit code. Throws
/// ingest::QueryError for a bad query, IngestError / plume::Error for a bad file or range.
int runInfoQuery(const std::string& file, const ingest::OpenOptions& options,
                 const InfoQueryArgs& args);

}  // namespace plume::cli
