// SPDX-License-Identifier: MIT
#pragma once

namespace plume {

/// Version string of this build ("0.1.0"), recorded in baked files and `--version`.
const char* versionString() noexcept;

}  // namespace plume
