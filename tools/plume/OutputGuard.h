// SPDX-License-Identifier: MIT
// Outputs never overwrite inputs (issue 12): every path a command writes (PNG, frames folder,
// movie, scene, screenshot, the demo's --out) is checked before any work against the files the
// command reads (each series member), the cache folder, and whether its folder accepts a file.
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace plume::cli {

/// One path a command will write: the flag that named it, what it is ("the PNG"), the path.
struct Output {
    std::string flag, what;
    std::filesystem::path path;
};

class OutputGuard {
  public:
    /// `inputs`: every file the command reads (ingest::Dataset::files()); `cacheRoot`: the disk
    /// cache's folder (empty: none), inside which nothing but the cache is written.
    OutputGuard(const std::vector<std::string>& inputs, const std::filesystem::path& cacheRoot);

    /// Throws plume::Error naming the flag, the output and the input when `o` is an input (the
    /// same path once links are followed, or the same device and inode: a hard link) or lies in
    /// the cache folder.
    void refuseInputs(const Output& o) const;
    /// refuseInputs; an existing folder at the path is refused; with `probe`, its folder must
    /// accept a new file (one is made and removed). Throws plume::Error "cannot write WHAT PATH
    /// (FLAG): REASON" with the OS's reason.
    void checkFile(const Output& o, bool probe = true) const;
    /// A folder files are written into (made when missing): refuseInputs; an existing file at the
    /// path is refused; the folder, or the nearest existing one above it, must accept a new file.
    void checkFolder(const Output& o) const;

    /// Throws plume::Error when two of `outputs` name the same file (the second would replace the
    /// first): e.g. `-o x.png --save-scene x.png`.
    static void refuseCollisions(const std::vector<Output>& outputs);

    /// A path with its links followed: `entry` is the directory entry a rename replaces (its folder
    /// resolved), `target` where the links lead, `id` the device and inode there when it exists.
    struct Resolved {
        std::filesystem::path entry, target;
        std::optional<std::pair<std::uint64_t, std::uint64_t>> id;
    };
    static Resolved resolve(const std::filesystem::path& path);

  private:
    struct Input {
        std::string given;
        Resolved at;
    };
    std::vector<Input> mInputs;
    std::filesystem::path mCacheRoot;  // as given, for messages
    std::optional<Resolved> mCache;
};

}  // namespace plume::cli
