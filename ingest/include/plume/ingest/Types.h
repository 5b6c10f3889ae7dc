// SPDX-License-Identifier: MIT
#pragma once
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace plume::ingest {

/// Element type of a dataset as stored in the file (values are converted on read).
enum class ScalarType {
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Float32,
    Float64
};

/// "float32", "int64", ...
const char* scalarTypeName(ScalarType type) noexcept;

/// Axis-aligned bounds in double precision; empty until something is added.
struct Bounds {
    glm::dvec3 lo{std::numeric_limits<double>::infinity()};
    glm::dvec3 hi{-std::numeric_limits<double>::infinity()};

    bool empty() const noexcept { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
    void extend(const glm::dvec3& p) noexcept;
    void extend(const Bounds& b) noexcept;
    glm::dvec3 size() const noexcept { return empty() ? glm::dvec3(0.0) : hi - lo; }
    glm::dvec3 centre() const noexcept { return empty() ? glm::dvec3(0.0) : 0.5 * (lo + hi); }
    /// Volume of the box (0 when empty or flat).
    double volume() const noexcept;
};

/// A per-particle quantity a layout offers: a scalar, or a vector joined from parts.
struct AttributeInfo {
    std::string name;    ///< user-facing name ("speed", "velocity")
    int components = 1;  ///< 1 for scalars, 3 for joined `name_0.._2`, ...
    ScalarType type = ScalarType::Float32;
    std::vector<std::string> sources;  ///< object names inside a step, one per component

    bool operator==(const AttributeInfo&) const = default;
};

/// What is known about one step without reading its particles.
struct StepInfo {
    double time = 0.0;
    bool timeFromFile = false;  ///< false: the step index stands in for the time
    std::size_t count = 0;      ///< particles declared by the file (before NaN/Inf drop)
    std::string location;       ///< where the step lives ("/Step#3", "positions[3]")
    std::vector<std::string> attributeNames;  ///< attributes present in this step
    std::optional<std::string> problem;       ///< why this step cannot be read, if it cannot
};

/// How particles are matched across steps (trajectory arrows need it).
enum class Identity {
    Ids,    ///< an id dataset in every step
    Index,  ///< the row index; reliable only while the count stays the same
};

}  // namespace plume::ingest
