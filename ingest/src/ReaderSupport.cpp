// SPDX-License-Identifier: MIT
// Small pieces the layout readers share.
#include <algorithm>

#include "Readers.h"

namespace plume::ingest {

std::vector<const AttributeInfo*> requestedAttributes(const std::vector<AttributeInfo>& available,
                                                      const ReadRequest& request,
                                                      const h5::Where& where,
                                                      const std::string& object) {
    std::vector<const AttributeInfo*> chosen;
    if (request.allAttributes) {
        for (const AttributeInfo& a : available) chosen.push_back(&a);
        return chosen;
    }
    for (const std::string& name : request.attributes) {
        auto it = std::find_if(available.begin(), available.end(),
                               [&](const AttributeInfo& a) { return a.name == name; });
        if (it == available.end()) {
            std::string have;
            for (const AttributeInfo& a : available) have += (have.empty() ? "" : ", ") + a.name;
            where.fail(object, "no attribute '" + name + "' in this step (it has: " +
                                   (have.empty() ? "none" : have) + ")");
        }
        chosen.push_back(&*it);
    }
    return chosen;
}

std::string problemText(const IngestError& e, const std::string& location) {
    if (e.object().empty() || e.object() == location) return e.reason();
    return e.object() + ": " + e.reason();
}

void addAttribute(std::vector<AttributeInfo>& all, const AttributeInfo& a) {
    if (std::none_of(all.begin(), all.end(),
                     [&](const AttributeInfo& b) { return b.name == a.name; }))
        all.push_back(a);
}

}  // namespace plume::ingest
