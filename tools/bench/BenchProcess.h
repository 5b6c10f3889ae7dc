// SPDX-License-Identifier: MIT
// What every benchmark driver prints beside its figures: the process's memory and the machine's
// load. Needs plume::core only (every driver links it through a module).
#pragma once
#include <cstdio>
#include <cstdlib>
#include <string>

#include "plume/Bytes.h"
#include "plume/ProcessMemory.h"

namespace plume::bench {

/// The process's peak resident set in MiB (0 when unknown).
inline double peakRssMiB() {
    return toMiB(double(peakResidentBytes()));
}
/// Resets the peak to the resident set now, so each row of a table reports its own peak.
inline void resetPeakRss() {
    resetPeakResident();
}

/// The 1, 5 and 15 minute load averages, "a b c" ("?" when unknown).
inline std::string loadAverage() {
    std::FILE* f = std::fopen("/proc/loadavg", "r");
    if (!f) return "?";
    double a = 0, b = 0, c = 0;
    const int n = std::fscanf(f, "%lf %lf %lf", &a, &b, &c);
    std::fclose(f);
    if (n != 3) return "?";
    char text[64];
    std::snprintf(text, sizeof text, "%.2f %.2f %.2f", a, b, c);
    return text;
}
/// The 1 minute load average (0 when unknown).
inline double loadAverage1() {
    return std::atof(loadAverage().c_str());
}

}  // namespace plume::bench
