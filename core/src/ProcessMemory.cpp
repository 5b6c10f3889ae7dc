// SPDX-License-Identifier: MIT
#include "plume/ProcessMemory.h"

#include <cstdio>
#include <cstring>

namespace plume {

namespace {

/// A "Name:   1234 kB" line of /proc/self/status, in bytes; 0 when absent.
std::size_t statusBytes(const char* field) noexcept {
    std::FILE* f = std::fopen("/proc/self/status", "r");
    if (!f) return 0;
    const std::size_t n = std::strlen(field);
    char line[256];
    unsigned long long kib = 0;
    while (std::fgets(line, sizeof line, f))
        if (std::strncmp(line, field, n) == 0 && line[n] == ':') {
            if (std::sscanf(line + n + 1, "%llu", &kib) != 1) kib = 0;
            break;
        }
    std::fclose(f);
    return std::size_t(kib) * 1024;
}

}  // namespace

std::size_t peakResidentBytes() noexcept {
    return statusBytes("VmHWM");
}
std::size_t residentBytes() noexcept {
    return statusBytes("VmRSS");
}

bool resetPeakResident() noexcept {
    std::FILE* f = std::fopen("/proc/self/clear_refs", "w");
    if (!f) return false;
    const bool wrote = std::fputs("5", f) >= 0;
    return std::fclose(f) == 0 && wrote;
}

}  // namespace plume
