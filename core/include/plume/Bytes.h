// SPDX-License-Identifier: MIT
// Byte sizes as people read and type them: the one formatter and the one parser.
#pragma once
#include <cstddef>
#include <string>

namespace plume {

inline constexpr double kMiB = 1024.0 * 1024.0;

/// `bytes` in MiB, for a figure whose line or column names the unit itself.
constexpr double toMiB(double bytes) noexcept {
    return bytes / kMiB;
}

/// "512 B", "1.50 KiB", "3.25 GiB": binary units up to EiB, two decimals above bytes.
std::string formatBytes(double bytes);

/// "12.3": MiB with one decimal and no unit, for columns and lines that say "MiB".
std::string formatMiB(double bytes);

/// Parses "512MiB", "2GiB", "1e9", "3 KB" into bytes (KiB/MiB/GiB/TiB or K/M/G/T binary,
/// KB/MB/GB/TB decimal, B or nothing). Throws plume::UsageError on anything else, naming the
/// text (callers that know the flag name it: tools/plume's byteSizeFlag).
std::size_t parseByteSize(const std::string& text);

}  // namespace plume
