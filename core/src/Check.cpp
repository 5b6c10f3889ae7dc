// SPDX-License-Identifier: MIT
#include "plume/Check.h"

#include <charconv>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <string>

namespace plume::detail {

namespace {

/// The build runs the compiler from build/, so __FILE__ reads "../cache/src/X.cpp": drop the
/// leading "./" and "../" that name the build folder, keep the path in the tree.
std::string_view treePath(const char* file) {
    std::string_view f(file);
    while (f.starts_with("../") || f.starts_with("./"))
        f.remove_prefix(f.starts_with("./") ? 2 : 3);
    return f;
}

[[noreturn]] void fail(std::string message, const char* file, int line) {
    message += " at ";
    message += treePath(file);
    message += ':';
    message += std::to_string(line);
    throw CheckFailure(message);
}

}  // namespace

void checkFailed(const char* expression, const char* file, int line) {
    fail(std::string("check failed: ") + expression, file, line);
}

void checkFailed(const char* expression, const std::string& a, const std::string& b,
                 const char* file, int line) {
    fail(std::string("check failed: ") + expression + " (" + a + " vs " + b + ")", file, line);
}

std::string checkValue(long long v) {
    return std::to_string(v);
}
std::string checkValue(unsigned long long v) {
    return std::to_string(v);
}

// The shortest text that reads back as the same value: the values that failed, exactly.
std::string checkValue(double v) {
    char buf[40];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

std::string checkFloat(float v) {
    char buf[40];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

std::string checkBool(bool v) {
    return v ? "true" : "false";
}

std::string checkAddress(const void* p) {
    if (!p) return "nullptr";
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%" PRIxPTR, reinterpret_cast<std::uintptr_t>(p));
    return buf;
}

std::string checkString(std::string_view s) {
    std::string out = "\"";
    out.append(s.substr(0, 200));
    if (s.size() > 200) out += "...";
    return out + "\"";
}

}  // namespace plume::detail
