// SPDX-License-Identifier: MIT
// Whole-or-nothing files that cannot lie: bytes go to a unique temporary name beside the target
// (locked while written, so a cleaner can tell a live writer from a killed one), every write,
// fsync and close is checked, the size on disk is verified, then the temporary is renamed over
// the target and the folder fsynced. Readers never see a partial file; concurrent writers of
// one target leave one of their complete files.
#pragma once
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "plume/Error.h"
#include "plume/cache/CheckedWrite.h"  // and its test hook, testing::injectWriteFault

namespace plume::cache {

/// A cache write that failed. `error()` is the errno (ENOSPC: "no space left on the device").
class CacheWriteError : public plume::Error {
  public:
    CacheWriteError(const std::string& message, int error) : plume::Error(message), mError(error) {}
    int error() const noexcept { return mError; }

  private:
    int mError;
};

/// Publishes the concatenation of `parts` as `target`. Throws CacheWriteError naming the target
/// and the OS's reason; no temporary is left behind.
void publishAtomically(const std::filesystem::path& target,
                       std::initializer_list<std::string_view> parts);

/// A regular file opened read-only (FIFOs never block it), closed on destruction.
class ReadOnlyFile {
  public:
    /// fd() < 0 when `path` cannot be opened; throws plume::Error("not a regular file").
    explicit ReadOnlyFile(const std::filesystem::path& path);
    ~ReadOnlyFile();
    ReadOnlyFile(const ReadOnlyFile&) = delete;
    ReadOnlyFile& operator=(const ReadOnlyFile&) = delete;
    int fd() const noexcept { return mFd; }
    std::uint64_t size() const noexcept { return mSize; }

  private:
    int mFd = -1;
    std::uint64_t mSize = 0;
};

/// The whole file (one read); nullopt when it does not exist or cannot be opened. Throws
/// plume::Error when a read fails midway.
std::optional<std::string> readWholeFile(const std::filesystem::path& path);

/// Whether `fileName` is one of publishAtomically's temporaries.
bool isTemporaryName(std::string_view fileName);
/// Removes the temporaries in `folder` that no writer holds (their writer was killed) and that
/// are older than `minAge`; returns how many.
std::size_t removeStaleTemporaries(const std::filesystem::path& folder,
                                   std::chrono::seconds minAge);

}  // namespace plume::cache
