// SPDX-License-Identifier: MIT
// The files a user asks for (pictures, scenes), written so that a failure says why and leaves
// nothing half-written (issue 12): cache::writeChecked does the writing, as for cache entries;
// here the names (a hidden temporary that a folder series skips) and the messages.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace plume::render {

/// Writes `bytes` to `path` through a new, uniquely named hidden file in the same folder
/// (O_CREAT|O_EXCL: no other file is ever touched), every write, the fsync and the close checked
/// and the size verified, then renamed over `path`. `what` names the kind of file ("the PNG").
/// Throws plume::Error "cannot write WHAT PATH: REASON" (the OS's reason; an existing folder at
/// `path` is "is a folder"); the temporary file is removed on failure.
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes,
                         const std::string& what);

/// Whether a new file can be made in `folder`: creates a uniquely named one there (O_EXCL) and
/// removes it. nullopt when it could, else the OS's reason.
std::optional<std::string> cannotCreateIn(const std::filesystem::path& folder);

}  // namespace plume::render
