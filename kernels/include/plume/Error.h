// SPDX-License-Identifier: MIT
#pragma once
#include <stdexcept>
#include <string>

namespace plume {

/// Root of every error Plume throws on purpose; each module derives its own.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Version string of this build ("0.1.0"), recorded in baked files and `--version`.
const char* versionString() noexcept;

}  // namespace plume
