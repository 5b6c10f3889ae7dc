// SPDX-License-Identifier: MIT
#include "plume/Bytes.h"

#include <cmath>
#include <cstdio>
#include <exception>

#include "plume/Error.h"

namespace plume {

std::string formatBytes(double bytes) {
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    int u = 0;
    while (bytes >= 1024.0 && u < 6) bytes /= 1024.0, ++u;
    char buf[48];
    if (u == 0)
        std::snprintf(buf, sizeof buf, "%.0f B", bytes);
    else if (bytes >= 1024.0)  // beyond EiB: a size no machine has, still readable
        std::snprintf(buf, sizeof buf, "%.3g %s", bytes, units[u]);
    else
        std::snprintf(buf, sizeof buf, "%.2f %s", bytes, units[u]);
    return buf;
}

std::string formatMiB(double bytes) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.1f", toMiB(bytes));
    return buf;
}

std::size_t parseByteSize(const std::string& text) {
    std::size_t pos = 0;
    double value = 0;
    try {
        value = std::stod(text, &pos);
    } catch (const std::exception&) {
        throw UsageError("not a byte size: '" + text + "' (e.g. 512MiB, 2GiB, 1e9)");
    }
    std::string unit = text.substr(pos);
    while (!unit.empty() && unit.front() == ' ') unit.erase(unit.begin());
    double scale = 1;
    if (unit == "" || unit == "B")
        scale = 1;
    else if (unit == "KiB" || unit == "K" || unit == "k")
        scale = 1024.0;
    else if (unit == "MiB" || unit == "M")
        scale = 1024.0 * 1024;
    else if (unit == "GiB" || unit == "G")
        scale = 1024.0 * 1024 * 1024;
    else if (unit == "TiB" || unit == "T")
        scale = 1024.0 * 1024 * 1024 * 1024;
    else if (unit == "KB" || unit == "kB")
        scale = 1e3;
    else if (unit == "MB")
        scale = 1e6;
    else if (unit == "GB")
        scale = 1e9;
    else if (unit == "TB")
        scale = 1e12;
    else
        throw UsageError("unknown unit in byte size '" + text + "' (use KiB, MiB, GiB, TiB)");
    if (!(value >= 0) || !std::isfinite(value) || value * scale > 1.8e19)
        throw UsageError("byte size out of range: '" + text + "'");
    return static_cast<std::size_t>(value * scale);
}

}  // namespace plume
