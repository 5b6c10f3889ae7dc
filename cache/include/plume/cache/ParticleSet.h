// SPDX-License-Identifier: MIT
// The particles themselves as a cached product of a step (issue 8): frame-relative float
// positions, ids, and only the attributes a scene draws with (colour, radius, tensor), held in
// the streaming cache beside (or instead of) the baked density and counted in its budget.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace plume::ingest {
struct ParticleStep;  // kept out of this header: the StepCache sources compile without ingest/
}

namespace plume::cache {

/// Which attributes the particle product carries. An attribute is `name` (a vector's
/// magnitude when it has several components) or `name[k]` (component k). Empty: not read.
struct ParticleRequest {
    std::string colour;  ///< drives the colour map
    std::string radius;  ///< per-particle radius (world units)
    std::string tensor;  ///< symmetric 3x3 tensor: 6 components (xx, xy, xz, yy, yz, zz) or 9
    bool operator==(const ParticleRequest&) const = default;
};

struct ParticleSet {
    std::size_t count = 0;
    std::vector<float> xyz;         ///< 3 per particle, relative to the bake plan's frame origin
    std::vector<std::int64_t> ids;  ///< one per particle (the file's, or its row index)
    std::string colourName;         ///< as requested ("" when no colour attribute)
    std::vector<float> colour;      ///< one per particle, or empty
    std::array<float, 2> colourRange{0, 0};  ///< finite min and max of `colour` (0, 0 when none)
    std::vector<float> radius;  ///< one per particle, or empty (the scene's global radius)
    /// Ellipsoids: 9 per particle, the glyph's three principal semi-axes as column vectors in
    /// units of the sphere radius (eigenvectors of the tensor scaled by |eigenvalue| / the
    /// median over particles of the largest |eigenvalue|, clamped to [0.05, 4]). Empty: spheres.
    std::vector<float> axes;
    std::array<float, 3> lo{0, 0, 0}, hi{0, 0, 0};  ///< bounds of xyz (frame-relative)
    float spacing = 0;  ///< r0 of the radius rule (radius of a sphere of volume V / N): the default
                        ///< radius scale
    std::size_t nonFinite = 0;  ///< attribute values that were NaN/Inf (kept, drawn in grey)

    std::size_t bytes() const noexcept {
        return sizeof(*this) + xyz.capacity() * sizeof(float) +
               ids.capacity() * sizeof(std::int64_t) +
               (colour.capacity() + radius.capacity() + axes.capacity()) * sizeof(float) +
               colourName.capacity();
    }
};

/// Builds the product from a step whose attributes include those of `request` (positions are
/// re-expressed relative to `frameOrigin`). Throws plume::Error naming the attribute when it
/// is missing or has the wrong number of components.
ParticleSet makeParticleSet(const ingest::ParticleStep& step, const ParticleRequest& request,
                            const std::array<double, 3>& frameOrigin, float spacing);

/// The attribute names a request needs read from the file (selectors stripped).
std::vector<std::string> attributesToRead(const ParticleRequest& request);

/// Eigen-decomposition of a symmetric 3x3 tensor (row-major 9 values; symmetrised first):
/// unit eigenvectors as columns (`vectors[3 * col + k]`) and their eigenvalues (Jacobi
/// rotations, double precision).
struct Eigen3 {
    std::array<double, 9> vectors;
    std::array<double, 3> values;
};
Eigen3 symmetricEigen(const std::array<double, 9>& tensor) noexcept;

}  // namespace plume::cache
