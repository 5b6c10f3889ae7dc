// SPDX-License-Identifier: MIT
// This process's memory as Linux reports it (/proc/self/status): what `plume play`, the
// benchmarks and the memory-bound tests print beside their figures.
#pragma once
#include <cstddef>

namespace plume {

/// Peak resident set (VmHWM) in bytes; 0 when /proc/self/status cannot be read.
std::size_t peakResidentBytes() noexcept;

/// Resident set now (VmRSS) in bytes; 0 when unknown.
std::size_t residentBytes() noexcept;

/// Resets the peak to the resident set now (/proc/self/clear_refs "5", Linux >= 4.0), so the
/// next peakResidentBytes() measures from here. False when it could not be done (then the
/// peak still holds whatever came before).
bool resetPeakResident() noexcept;

}  // namespace plume
