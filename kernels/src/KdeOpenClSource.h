// SPDX-License-Identifier: MIT
// Private to kernels/: the text of kernels/kde.cl, compiled into the library at build time.
#pragma once

namespace plume::kernels::detail {
extern const char* const kKdeClSource;
}  // namespace plume::kernels::detail
