// SPDX-License-Identifier: MIT
#include "plume/render/ColourMap.h"

#include <algorithm>
#include <cmath>

#include "plume/Error.h"

namespace plume::render {

const std::vector<ColourMap>& colourMaps() {
    static const std::vector<ColourMap> maps = {
#include "ColourMapTables.inc"
    };
    return maps;
}

const ColourMap& colourMap(const std::string& name) {
    std::string known;
    for (const ColourMap& m : colourMaps()) {
        if (m.name == name) return m;
        known += (known.empty() ? "" : ", ") + m.name;
    }
    throw plume::UsageError("unknown colour map '" + name + "' (" + known + ")");
}

std::array<float, 3> ColourMap::at(double t) const noexcept {
    if (!(t > 0)) return table[0];
    const double x = std::min(t, 1.0) * 255.0;
    const std::size_t i = std::min<std::size_t>(std::size_t(x), 254);
    const float f = float(x - double(i));
    std::array<float, 3> c;
    for (int k = 0; k < 3; ++k)
        c[std::size_t(k)] = table[i][std::size_t(k)] * (1 - f) + table[i + 1][std::size_t(k)] * f;
    return c;
}

}  // namespace plume::render
