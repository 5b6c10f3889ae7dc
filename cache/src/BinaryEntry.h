// SPDX-License-Identifier: MIT
// Small binary cache entries (trajectory arrows, ambient occlusion): a byte writer and a bounds-
// checked reader of plain values, and the frame every entry shares: an 8-byte magic, the
// payload, an FNV-1a checksum of everything before it, published atomically.
#pragma once
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "plume/Error.h"

namespace plume::cache {

struct ByteWriter {
    std::string bytes;
    template <class T>
    void put(const T& v) {
        bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    template <class T>
    void putAll(const std::vector<T>& v) {
        bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    }
};

/// Reads what a ByteWriter wrote; throws plume::Error("truncated") past the end.
struct ByteReader {
    const std::string& bytes;
    std::size_t at = 0;
    template <class T>
    T get() {
        if (bytes.size() - at < sizeof(T)) throw plume::Error("truncated");
        T v;
        std::memcpy(&v, bytes.data() + at, sizeof v);
        at += sizeof v;
        return v;
    }
    template <class T>
    void getAll(std::vector<T>& v, std::uint64_t n) {
        if (n > (bytes.size() - at) / sizeof(T)) throw plume::Error("truncated");
        v.resize(std::size_t(n));
        std::memcpy(v.data(), bytes.data() + at, std::size_t(n) * sizeof(T));
        at += std::size_t(n) * sizeof(T);
    }
};

/// Writes magic + payload + checksum to `path` atomically. Throws plume::Error naming the file.
void writeEntry(const std::filesystem::path& path, const char (&magic)[8], const std::string& payload);
/// The payload of the entry at `path` (magic and checksum checked). Throws plume::Error (without
/// the path: callers add it) for a missing, foreign or damaged file.
std::string readEntry(const std::filesystem::path& path, const char (&magic)[8]);

}  // namespace plume::cache
