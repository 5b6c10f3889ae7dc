// SPDX-License-Identifier: MIT
// `plume render --movie out.mp4`: the PNG frames of a range encoded by the ffmpeg program (not a
// library dependency: found on PATH when the user has it installed).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace plume::cli {

/// `explicitPath` when given and executable, else ffmpeg on PATH; empty when there is none.
std::string findFfmpeg(const std::string& explicitPath = {});
/// Encodes `frames` (PNG files of one size, in order) into `movie` at `fps` frames per second
/// (H.264 in yuv420p for .mp4/.mov/.mkv, else whatever ffmpeg picks for the extension). Runs ffmpeg
/// without a shell, writes to a temporary file beside `movie` and renames it on success. Throws
/// plume::Error when ffmpeg is missing (naming the Debian package) or fails (with its last lines).
void encodeMovie(const std::vector<std::filesystem::path>& frames,
                 const std::filesystem::path& movie, double fps,
                 const std::string& ffmpegPath = {});

}  // namespace plume::cli
