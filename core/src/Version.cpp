// SPDX-License-Identifier: MIT
#include "plume/Version.h"

namespace plume {
const char* versionString() noexcept {
    return PLUME_VERSION_STRING;
}
}  // namespace plume
