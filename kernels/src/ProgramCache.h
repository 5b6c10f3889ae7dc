// SPDX-License-Identifier: MIT
// Private to kernels/ (and its tests): the on-disk cache of compiled OpenCL programs. No OpenCL
// types here. An entry is one file named by the hash of its key:
//   "PLUMECLB" | u32 format version | u64 key hash (2x) | u64 payload size | u64 payload FNV-1a |
//   payload (the driver's program binary)
// so a torn, truncated or foreign file is recognised before the driver sees it.
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace plume::kernels::programcache {

/// $PLUME_CL_CACHE, else $XDG_CACHE_HOME/plume/opencl, else $HOME/.cache/plume/opencl; empty
/// when none of them is set.
std::filesystem::path directory();

/// The key of a compiled program: everything that changes the binary.
std::string key(std::string_view source, std::string_view options, std::string_view deviceName,
                std::string_view driverVersion, std::string_view platformVersion);

/// File name of the entry for `key` ("<32 hex digits>.clbin").
std::string fileName(std::string_view key);

/// The bytes of an entry holding `payload` for `key`.
std::string encode(std::string_view key, std::string_view payload);

/// The payload of an entry, or nullopt with `*problem` saying why the bytes are not an entry
/// for `key` (bad magic, other version, other key, truncated, checksum mismatch).
std::optional<std::string> decode(std::string_view key, std::string_view bytes,
                                  std::string* problem = nullptr);

/// Reads a whole file; nullopt when it cannot be opened.
std::optional<std::string> readFile(const std::filesystem::path& path);

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`, so readers
/// see the old file or the new one, never half of one. Returns an error message, or "" on
/// success; never throws.
std::string writeAtomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace plume::kernels::programcache
