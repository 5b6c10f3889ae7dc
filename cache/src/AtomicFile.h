// SPDX-License-Identifier: MIT
// Whole-or-nothing files: write under a unique temporary name beside the target, fsync, rename
// over the target, fsync the folder. Readers never see a partial file; concurrent writers of
// the same target leave one of their complete files.
#pragma once
#include <filesystem>
#include <functional>
#include <string>

namespace plume::cache {

/// Calls `write(tmpPath)` to produce the file, then publishes it as `target`. On any failure
/// the temporary file is removed and plume::Error names `target` and the reason.
void publishAtomically(const std::filesystem::path& target,
                       const std::function<void(const std::filesystem::path&)>& write);

/// Reads a whole small file; empty when it does not exist.
std::string readSmallFile(const std::filesystem::path& path);

/// An exclusive advisory lock on `path` (created if needed), released on destruction.
class FileLock {
public:
    explicit FileLock(const std::filesystem::path& path);
    ~FileLock();
    FileLock(const FileLock&) = delete;
    FileLock& operator=(const FileLock&) = delete;

private:
    int mFd = -1;
};

}  // namespace plume::cache
