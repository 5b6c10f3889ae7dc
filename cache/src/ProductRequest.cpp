// SPDX-License-Identifier: MIT
#include "plume/cache/ProductRequest.h"

#include <algorithm>

namespace plume::cache {

const char* productKindName(ProductKind kind) noexcept {
    switch (kind) {
        case ProductKind::Density:
            return "density";
        case ProductKind::Gradient:
            return "gradient";
        case ProductKind::Particles:
            return "particles";
        case ProductKind::Occlusion:
            return "ambient occlusion";
        case ProductKind::Arrows:
            return "arrows";
    }
    return "?";
}

std::vector<ProductKind> ProductRequest::kinds() const {
    std::vector<ProductKind> k;
    if (density) k.push_back(ProductKind::Density);
    if (density && gradient) k.push_back(ProductKind::Gradient);
    if (particles) k.push_back(ProductKind::Particles);
    if (occlusion) k.push_back(ProductKind::Occlusion);
    if (arrows) k.push_back(ProductKind::Arrows);
    return k;
}

bool ProductRequest::has(ProductKind kind) const {
    const std::vector<ProductKind> k = kinds();
    return std::find(k.begin(), k.end(), kind) != k.end();
}

std::string ProductRequest::describe() const {
    std::string out;
    for (const ProductKind k : kinds()) {
        if (!out.empty()) out += " + ";
        out += productKindName(k);
        if (k == ProductKind::Density && bricks) {
            out += std::string(" (") + texelFormatName(*bricks) + " bricks)";
        } else if (k == ProductKind::Particles) {
            std::string attrs;
            for (const auto& [what, name] : {std::pair{"colour", &particles->colour},
                                             {"radius", &particles->radius},
                                             {"tensor", &particles->tensor}})
                if (!name->empty())
                    attrs += std::string(attrs.empty() ? "" : ", ") + what + " " + *name;
            if (!attrs.empty()) out += " (" + attrs + ")";
        } else if (k == ProductKind::Occlusion) {
            out += " (" + std::to_string(occlusion->samples) + " samples)";
        } else if (k == ProductKind::Arrows) {
            out += " (window " + std::to_string(arrows->window) + ")";
        }
    }
    return out.empty() ? "nothing" : out;
}

std::optional<std::string> ProductRequest::problem() const {
    if (gradient && !density) return "a gradient was asked for without its density";
    if (gradient && bricks)
        return "a baked gradient is kept only in the vdb form (--volume-format vdb); the compact "
               "bricks are shaded "
               "from central differences";
    return std::nullopt;
}

}  // namespace plume::cache
