// SPDX-License-Identifier: MIT
// The one checked writer under every file Plume writes (cache entries, PNGs, scenes): every
// write(2) checked and continued after a short one, fsync checked, the size on disk compared
// with the bytes handed over. Callers name files, pick temporary names and word their messages.
#pragma once
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string_view>

namespace plume::cache {

/// Why a checked write failed: the call ("write", "fsync", "fstat", or "size" when the file on
/// disk is not as long as the bytes written) and its errno (0 for a write that made no progress).
struct WriteFailure {
    const char* call = "write";
    int error = 0;
    std::uint64_t onDisk = 0, expected = 0;  ///< for "size"
};

/// Writes the concatenation of `parts` to `fd`, fsyncs it and checks its size. nullopt when all
/// of it is on disk.
std::optional<WriteFailure> writeChecked(int fd, std::initializer_list<std::string_view> parts);

/// Test hooks: make the next writes fail as a full disk, a short write or a killed process would.
namespace testing {
struct WriteFault {
    std::size_t afterBytes = 0;  ///< bytes of a file written before the fault
    int error = 28;              ///< errno of the failing write (ENOSPC); 0: a write of 0 bytes
    bool kill = false;           ///< SIGKILL the process at the fault (a kill -9 mid-write)
};
/// Applies to every checked write until cleared with nullopt (process-wide).
void injectWriteFault(std::optional<WriteFault> fault);
}  // namespace testing

}  // namespace plume::cache
