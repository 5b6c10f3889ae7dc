// SPDX-License-Identifier: MIT
#include "ColourMapTexture.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include "plume/render/ColourMap.h"

namespace plume::render {

void updateColourMapTexture(gl::Texture& texture, std::string& current, const std::string& name) {
    if (texture && current == name) return;
    const ColourMap& cm = colourMap(name);
    texture = gl::createTexture(GL_TEXTURE_2D);
    std::vector<std::uint8_t> rgba(256 * 4, 255);
    for (std::size_t i = 0; i < 256; ++i)
        for (std::size_t c = 0; c < 3; ++c)
            rgba[4 * i + c] = std::uint8_t(std::lround(cm.table[i][c] * 255.0f));
    glTextureStorage2D(texture.get(), 1, GL_RGBA8, 256, 1);
    glTextureSubImage2D(texture.get(), 0, 0, 0, 256, 1, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    glTextureParameteri(texture.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(texture.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(texture.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(texture.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    current = name;
}

}  // namespace plume::render
