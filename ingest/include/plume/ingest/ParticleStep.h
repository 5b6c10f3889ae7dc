// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "plume/ingest/Types.h"

namespace plume::ingest {

/// One attribute's values for the kept particles: `values[i * components + c]`.
struct AttributeData {
    std::string name;
    int components = 1;
    std::vector<float> values;
};

/// Rows dropped at read for a NaN/Inf position (or an offset beyond float range): the first
/// kKept of them, as read, so that a query can still name them (Query::evaluateDropped).
struct DroppedRows {
    static constexpr std::size_t kKept = 1024;
    std::vector<std::int64_t> ids;          ///< id from the file, or the row index
    std::vector<double> positions;          ///< xyz as read
    std::vector<AttributeData> attributes;  ///< the attributes read, for these rows
    std::size_t count() const noexcept { return positions.size() / 3; }
};

/// The particles of one step, as every later stage sees them.
///
/// Positions are a double-precision `origin` plus float `offsets`: the origin is the
/// per-axis median of the step's positions (of a sample of the first 2^16 rows), so an
/// offset's float rounding is relative to the bulk cloud's extent, not to its distance from
/// zero: a cloud 1e-3 wide at x = 1e8 keeps ~1e-10 resolution (a float position would be
/// rounded to 8), and one runaway particle does not coarsen the rest. Particles with a NaN
/// or Inf coordinate, or an offset beyond float range, are dropped (and counted) before
/// anything is stored. 12 bytes per particle instead of 24 for double positions.
struct ParticleStep {
    std::size_t index = 0;  ///< position in the dataset's step order (0-based)
    double time = 0.0;
    glm::dvec3 origin{0.0};
    std::vector<float> offsets;     ///< xyz interleaved, 3 * count()
    std::vector<std::int64_t> ids;  ///< id from the file, or the file's row index
    bool idsFromFile = false;
    /// Kept particles whose file id repeats an earlier one of this step (0 for row-index
    /// ids): trajectories refuse such a step, since an id no longer names one particle.
    std::size_t duplicateIds = 0;
    /// Rows whose (float) file id was NaN or infinite (NaN reads as INT64_MIN).
    std::size_t nonFiniteIds = 0;
    std::vector<AttributeData> attributes;  ///< only those requested
    Bounds bounds;                          ///< of the kept positions, in double
    std::size_t droppedNonFinite = 0;       ///< rows dropped for a NaN/Inf coordinate
    DroppedRows dropped;                    ///< the first DroppedRows::kKept of those rows
    std::vector<std::string> warnings;

    std::size_t count() const noexcept { return offsets.size() / 3; }
    glm::dvec3 position(std::size_t i) const noexcept {
        return origin + glm::dvec3(offsets[3 * i], offsets[3 * i + 1], offsets[3 * i + 2]);
    }
    /// The attribute named `name`, or nullptr when it was not read.
    const AttributeData* attribute(std::string_view name) const noexcept;
    /// Why this step is inconsistent (lengths that disagree, non-finite offsets), or nullopt.
    std::optional<std::string> problem() const;
};

}  // namespace plume::ingest
