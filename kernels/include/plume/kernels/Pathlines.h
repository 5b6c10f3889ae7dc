// SPDX-License-Identifier: MIT
// Pathline clustering for trajectory arrows (first paper, section 4.4, after Bürger et al.):
// drop pathlines shorter than a minimum arc length, then greedy clusters: the next unclustered
// pathline in index order is the reference, every unclustered pathline whose similarity (sum of
// squared distances between corresponding positions over the window) is strictly below the
// threshold joins it, the reference is the cluster's arrow; clusters below a minimum size are
// dropped. Two implementations with the same answer: the paper's O(n^2) loop and a spatial
// hash on the pathlines' centroids that compares only candidates that can be within the threshold.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace plume::kernels {

/// `count()` pathlines of `window` positions each, oldest first, in one frame (float xyz):
/// pathline i, position s at xyz[3 * (i * window + s)].
struct Pathlines {
    std::size_t window = 0;
    std::vector<float> xyz;
    std::size_t count() const noexcept { return window ? xyz.size() / (3 * window) : 0; }
};

struct ClusterSettings {
    double threshold = 0;  ///< squared length; similarity < threshold joins a cluster
    double minLength = 0;  ///< pathlines with arc length < minLength are dropped first
    std::size_t minClusterSize =
        1;  ///< clusters with fewer members (reference included) are dropped
};

struct Clusters {
    /// Per pathline: the cluster it belongs to (index into `reference`, in formation order),
    /// or -1 when it was dropped for being shorter than the minimum length.
    std::vector<std::int32_t> clusterOf;
    std::vector<std::uint32_t> reference;  ///< per cluster formed: its reference pathline
    std::vector<std::uint32_t> size;       ///< per cluster formed: members, reference included
    std::vector<std::uint32_t> kept;       ///< clusters with size >= minClusterSize, in order
    std::size_t tooShort = 0;              ///< pathlines dropped by the length filter
    std::size_t inDropped = 0;             ///< pathlines in clusters dropped for their size
    std::uint64_t pairTests = 0;           ///< similarity evaluations (what the hash saves)
};

/// Sum over the window of squared distances between pathlines i and j, in double.
double pathlineSimilarity(const Pathlines& p, std::size_t i, std::size_t j) noexcept;
/// Sum of the distances between consecutive positions of pathline i, in double.
double pathlineLength(const Pathlines& p, std::size_t i) noexcept;

/// The paper's loop, every unclustered pair compared: the reference the fast one is tested
/// against (and the benchmark's peer). Throws plume::Error on NaN settings or more than 2^31
/// pathlines. `maxReferences` stops after that many clusters (benchmarks time a prefix and
/// extrapolate; the clusters formed are complete, the rest of the pathlines stay unassigned as -2).
Clusters clusterPathlinesBruteForce(const Pathlines& p, const ClusterSettings& s,
                                    std::size_t maxReferences = std::size_t(-1));
/// Same clusters, same order: references in index order, candidates only from the 27 cells of
/// a hash of the pathlines' centroids with cells >= sqrt(threshold / window) wide (a pathline
/// within the threshold has its centroid that close, by Cauchy-Schwarz). Throws like the brute
/// force.
Clusters clusterPathlines(const Pathlines& p, const ClusterSettings& s);

}  // namespace plume::kernels
