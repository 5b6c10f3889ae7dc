// SPDX-License-Identifier: MIT
// What every benchmark driver prints beside its figures: the process's memory and the machine's
// load. No dependencies: any driver can include it.
#pragma once
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace plume::bench {

/// A field of /proc/self/status in MiB ("VmHWM:" peak RSS, "VmRSS:" now); 0 when unknown.
inline double statusMiB(const char* field) {
    std::FILE* f = std::fopen("/proc/self/status", "r");
    if (!f) return 0;
    char line[256];
    double kib = 0;
    const std::size_t n = std::strlen(field);
    while (std::fgets(line, sizeof line, f))
        if (std::strncmp(line, field, n) == 0) {
            kib = std::atof(line + n);
            break;
        }
    std::fclose(f);
    return kib / 1024.0;
}
inline double peakRssMiB() { return statusMiB("VmHWM:"); }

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
inline double loadAverage1() { return std::atof(loadAverage().c_str()); }

}  // namespace plume::bench
