// SPDX-License-Identifier: MIT
#include "plume/render/Image.h"

#include <algorithm>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <cmath>
#include <limits>
#include <string>

#include "plume/Error.h"
#include "plume/render/OutputFile.h"

namespace plume::render {

void writePng(const Image& image, const std::filesystem::path& path) {
    if (image.width <= 0 || image.height <= 0 ||
        image.rgba.size() != std::size_t(image.width) * std::size_t(image.height) * 4)
        throw plume::Error(path.string() + ": cannot write an empty or malformed image");
    // Encoded in memory, then written with every call checked: stb's own file writer says
    // neither why it failed nor whether all bytes arrived.
    std::string png;
    auto append = [](void* context, void* data, int size) {
        static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                                   std::size_t(size));
    };
    if (!stbi_write_png_to_func(append, &png, image.width, image.height, 4, image.rgba.data(),
                                image.width * 4))
        throw plume::Error("cannot write the PNG " + path.string() + ": the encoder failed");
    writeFileAtomically(path, png, "the PNG");
}

Image readPng(const std::filesystem::path& path) {
    int w = 0, h = 0, n = 0;
    unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 4);
    if (!data)
        throw plume::Error(path.string() + ": cannot read the PNG: " + stbi_failure_reason());
    Image img{w, h, std::vector<std::uint8_t>(data, data + std::size_t(w) * std::size_t(h) * 4)};
    stbi_image_free(data);
    return img;
}

ImageDifference compareImages(const Image& a, const Image& b, int tolerance) {
    if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size())
        throw plume::Error("compareImages: the images differ in size");
    ImageDifference d;
    double sq = 0;
    std::size_t over = 0;
    const std::size_t pixels = std::size_t(a.width) * std::size_t(a.height);
    for (std::size_t p = 0; p < pixels; ++p) {
        bool off = false;
        for (int c = 0; c < 3; ++c) {
            const double e = std::abs(double(a.rgba[4 * p + std::size_t(c)]) -
                                      double(b.rgba[4 * p + std::size_t(c)]));
            d.maxAbs = std::max(d.maxAbs, e);
            d.meanAbs += e;
            sq += e * e;
            off = off || e > tolerance;
        }
        over += off;
    }
    d.meanAbs /= double(3 * pixels);
    const double mse = sq / double(3 * pixels);
    d.psnr =
        mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : std::numeric_limits<double>::infinity();
    d.fractionOver = double(over) / double(pixels);
    return d;
}

void flipRows(Image& img) noexcept {
    const std::size_t row = std::size_t(img.width) * 4;
    for (int y = 0; y < img.height / 2; ++y)
        std::swap_ranges(img.rgba.begin() + std::ptrdiff_t(std::size_t(y) * row),
                         img.rgba.begin() + std::ptrdiff_t(std::size_t(y + 1) * row),
                         img.rgba.begin() + std::ptrdiff_t(std::size_t(img.height - 1 - y) * row));
}

}  // namespace plume::render
