// SPDX-License-Identifier: MIT
// Private to kernels/ and its tests: the text of kernels/src/ClShared.h and kernels/kde.cl,
// compiled into the library at build time, and the KDE program's source made of the two.
#pragma once
#include <string>

namespace plume::kernels::detail {
extern const char* const kClSharedSource;  ///< kernels/src/ClShared.h
extern const char* const kKdeClSource;     ///< kernels/kde.cl

/// ClShared.h's text, then kde.cl's (line numbers in build logs count from kde.cl's first line).
const std::string& kdeProgramSource();
}  // namespace plume::kernels::detail
