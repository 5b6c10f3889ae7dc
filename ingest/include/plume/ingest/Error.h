// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <optional>
#include <string>

#include "plume/Error.h"

namespace plume::ingest {

/// Everything ingest refuses: names the file, the object inside it, the step (when one is
/// concerned) and what is wrong. The message reads "FILE: OBJECT (step N): REASON".
class IngestError : public plume::Error {
  public:
    IngestError(std::string file, std::string object, std::optional<std::size_t> step,
                std::string reason);

    const std::string& file() const noexcept { return mFile; }
    const std::string& object() const noexcept { return mObject; }
    std::optional<std::size_t> step() const noexcept { return mStep; }
    const std::string& reason() const noexcept { return mReason; }

  private:
    std::string mFile, mObject;
    std::optional<std::size_t> mStep;
    std::string mReason;
};

}  // namespace plume::ingest
