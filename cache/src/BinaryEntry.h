// SPDX-License-Identifier: MIT
// The envelope every cache entry shares (density and gradient .vdb files, ambient occlusion,
// trajectory arrows, and the products that come next), and a byte writer and bounds-checked
// reader of plain values for the binary payloads.
//
// An entry on disk is [payload][meta][trailer]: the payload is the product's own bytes (a plain
// OpenVDB file for the grids, so OpenVDB tools still open it: they stop before the trailer),
// meta a small JSON record (source key, step, parameters, the step's maximum density: what the
// index is derived from), and a 48-byte trailer:
//   magic "PLUMEENV" | u32 version | u32 kind | u64 payload bytes | u64 meta bytes |
//   u64 WordHash of the payload | u64 FNV-1a of meta + the trailer's first 40 bytes.
// Every byte is covered: the lengths must add up to the file's size and both checksums match
// before any parser (OpenVDB included) sees the payload.
#pragma once
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "plume/Error.h"
#include "plume/kernels/HugePages.h"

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
        v.clear();
        kernels::detail::resizeHuge(
            v, std::size_t(n));  // a fresh step's MiB: 2 MiB pages, not 4 KiB faults
        std::memcpy(v.data(), bytes.data() + at, std::size_t(n) * sizeof(T));
        at += std::size_t(n) * sizeof(T);
    }
};

/// What an entry holds; a file read as the wrong kind is refused.
enum class EntryKind : std::uint32_t {
    Density = 1,
    Gradient = 2,
    Occlusion = 3,
    Arrows = 4,
    Bricks = 5,
    Preview = 6,  ///< a step's preview (Preview.h): bricks of a subsample
    Extent = 7,   ///< a step's robust extent (the plan's first step)
    Tile = 8      ///< one slab's blocks of a step baked across processes (DiskCache::storeTile)
};

/// Publishes payload + meta + trailer at `path` atomically; returns the file's bytes. Throws
/// CacheWriteError (AtomicFile.h) naming the file and the OS's reason.
std::size_t writeEntry(const std::filesystem::path& path, EntryKind kind, std::string_view payload,
                       std::string_view meta);

struct EntryBytes {
    std::string payload;
    std::string meta;
};
/// The verified payload and meta of the entry at `path`. Throws plume::Error (without the path:
/// callers add it) for a missing, foreign, truncated or damaged file, or one written before
/// the envelope ("an older format").
EntryBytes readEntry(const std::filesystem::path& path, EntryKind kind);
/// The meta record alone (the trailer and meta: two small reads; the payload is not checked).
/// Throws like readEntry.
std::string readEntryMeta(const std::filesystem::path& path, EntryKind kind);

/// `text` cut to `max` bytes with "..." (messages built from file content stay short).
std::string capped(std::string_view text, std::size_t max = 160);

}  // namespace plume::cache
