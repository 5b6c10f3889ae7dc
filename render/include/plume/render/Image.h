// SPDX-License-Identifier: MIT
#pragma once
#include <cstdint>
#include <filesystem>
#include <vector>

namespace plume::render {

/// RGBA8, rows top to bottom.
struct Image {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;
};

/// Reverses the order of the rows in place (GL reads rows bottom to top; images run top to bottom).
void flipRows(Image& image) noexcept;

/// Writes a PNG (encoded in memory, then writeFileAtomically). Throws plume::Error
/// "cannot write the PNG PATH: REASON".
void writePng(const Image& image, const std::filesystem::path& path);
/// Reads a PNG as RGBA8. Throws plume::Error naming the path.
Image readPng(const std::filesystem::path& path);

struct ImageDifference {
    double maxAbs = 0;   ///< largest channel difference, 0..255
    double meanAbs = 0;  ///< over all RGB channels
    double psnr = 0;     ///< dB over RGB (infinity for identical images)
    double fractionOver =
        0;  ///< fraction of pixels with any RGB channel off by more than `tolerance`
};
/// Compares RGB of two images of the same size (throws plume::Error otherwise).
ImageDifference compareImages(const Image& a, const Image& b, int tolerance);

}  // namespace plume::render
