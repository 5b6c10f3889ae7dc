// SPDX-License-Identifier: MIT
// Private to ingest: how a path names the files of a series whose steps are files of their
// own (fileBased openPMD, PartType snapshots): a folder, a glob, or one member file.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace plume::ingest::series {

/// What the user named, before any file is opened.
struct Input {
    enum class Kind { File, Folder, Glob };
    Kind kind = Kind::File;
    std::string given;                    ///< as typed
    std::vector<std::string> candidates;  ///< Folder, Glob: the files, natural order
};

/// Classifies `path`: an existing folder, a pattern with `*`, `?` or `[` in its file name, or
/// anything else (a file, which may not exist: opening it reports that). Throws IngestError
/// for a folder without files, a pattern that matches nothing or wildcards in a folder name.
Input classify(const std::string& path);

/// A file name around its step number: `prefix`, digits, `suffix`.
struct NamePattern {
    std::string prefix, suffix;
    /// The number in `fileName` when it has this shape (any count of digits, any padding).
    std::optional<std::uint64_t> match(const std::string& fileName) const;
};

/// The pattern around the last run of digits before the extension of `fileName`
/// ("snap_012.hdf5" → "snap_", ".hdf5"); nullopt when the stem has no digits.
std::optional<NamePattern> numberedName(const std::string& fileName);
/// The pattern of an openPMD `iterationFormat` ("data%T.h5", "data_%06T.h5"); nullopt when
/// it holds no `%T`.
std::optional<NamePattern> iterationFormatName(const std::string& format);

struct Member {
    std::string path;
    std::optional<std::uint64_t> number;  ///< from the file name, when it matches the pattern
};

/// The members of the series `input` names, ordered by number, then name. `first` is the file
/// that was recognised (for a folder or a glob: the first candidate of the layout).
/// File: the files beside it whose names match `pattern` (just `first` when there is no
/// pattern or it does not match); Folder: the candidates matching `pattern` (without one:
/// those with an HDF5 signature); Glob: every candidate, so a damaged member is reported.
std::vector<Member> members(const Input& input, const std::string& first,
                            const std::optional<NamePattern>& pattern);

/// The file name part of a path ("snap_000.hdf5").
std::string fileName(const std::string& path);

}  // namespace plume::ingest::series
