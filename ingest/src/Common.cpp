// SPDX-License-Identifier: MIT
// IngestError, Bounds, ParticleStep and the byte-size helpers: the small shared pieces.
#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <glm/common.hpp>

#include "Util.h"
#include "plume/Bytes.h"
#include "plume/ingest/Dataset.h"
#include "plume/ingest/Error.h"
#include "plume/ingest/ParticleStep.h"
#include "plume/ingest/Types.h"

namespace plume::ingest {

namespace {
std::string composeMessage(const std::string& file, const std::string& object,
                           std::optional<std::size_t> step, const std::string& reason) {
    std::string msg = file.empty() ? std::string("<no file>") : file;
    msg += ": ";
    if (!object.empty()) msg += object + " ";
    if (step) msg += "(step " + std::to_string(*step) + ") ";
    if (!object.empty() || step) msg.back() = ':', msg += ' ';
    return msg + reason;
}
}  // namespace

IngestError::IngestError(std::string file, std::string object, std::optional<std::size_t> step,
                         std::string reason)
    : plume::Error(composeMessage(file, util::shown(object, 512), step,
                                  util::shown(reason, util::kMaxMessageBytes))),
      mFile(std::move(file)),
      mObject(util::shown(object, 512)),
      mStep(step),
      mReason(util::shown(reason, util::kMaxMessageBytes)) {}

const char* scalarTypeName(ScalarType type) noexcept {
    switch (type) {
        case ScalarType::Int8:
            return "int8";
        case ScalarType::UInt8:
            return "uint8";
        case ScalarType::Int16:
            return "int16";
        case ScalarType::UInt16:
            return "uint16";
        case ScalarType::Int32:
            return "int32";
        case ScalarType::UInt32:
            return "uint32";
        case ScalarType::Int64:
            return "int64";
        case ScalarType::UInt64:
            return "uint64";
        case ScalarType::Float32:
            return "float32";
        case ScalarType::Float64:
            return "float64";
    }
    return "?";
}

void Bounds::extend(const glm::dvec3& p) noexcept {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
}

void Bounds::extend(const Bounds& b) noexcept {
    if (b.empty()) return;
    extend(b.lo);
    extend(b.hi);
}

double Bounds::volume() const noexcept {
    const glm::dvec3 s = size();
    return s.x * s.y * s.z;
}

const AttributeData* ParticleStep::attribute(std::string_view name) const noexcept {
    for (const AttributeData& a : attributes)
        if (a.name == name) return &a;
    return nullptr;
}

std::optional<std::string> ParticleStep::problem() const {
    std::string out;
    auto add = [&out](const std::string& p) { out += (out.empty() ? "" : "; ") + p; };
    if (offsets.size() % 3 != 0) add("offsets are not a multiple of 3");
    const std::size_t n = count();
    if (ids.size() != n)
        add(std::to_string(ids.size()) + " ids for " + std::to_string(n) + " particles");
    for (const AttributeData& a : attributes)
        if (a.components < 1 || a.values.size() != n * static_cast<std::size_t>(a.components))
            add("attribute " + a.name + " has " + std::to_string(a.values.size()) + " values for " +
                std::to_string(n) + " particles x " + std::to_string(a.components));
    if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(origin.z))
        add("origin is not finite");
    for (float f : offsets)
        if (!std::isfinite(f)) {
            add("a position offset is not finite");
            break;
        }
    if (out.empty()) return std::nullopt;
    return out;
}

std::size_t halfThePhysicalMemory() {
    const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || pageSize <= 0) return std::size_t(4) << 30;
    return static_cast<std::size_t>(pages) * static_cast<std::size_t>(pageSize) / 2;
}

std::size_t OpenOptions::defaultMaxReadBytes() {
    if (const char* env = std::getenv("PLUME_MAX_READ"); env && *env) return parseByteSize(env);
    return halfThePhysicalMemory();
}

}  // namespace plume::ingest
