// SPDX-License-Identifier: MIT
#include "plume/kernels/Bake.h"

#include <tbb/info.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "plume/Bytes.h"
#include "plume/Error.h"
#include "plume/kernels/GridEstimate.h"
#include "plume/kernels/KdeOpenCl.h"

namespace plume::kernels {

Backend parseBackend(std::string_view name) {
    if (name == "auto") return Backend::Auto;
    if (name == "opencl") return Backend::OpenCl;
    if (name == "tbb") return Backend::Tbb;
    if (name == "reference") return Backend::Reference;
    throw plume::UsageError("unknown backend '" + std::string(name) +
                            "' (auto, opencl, tbb, reference)");
}

const char* backendName(Backend b) noexcept {
    switch (b) {
        case Backend::Auto:
            return "auto";
        case Backend::OpenCl:
            return "opencl";
        case Backend::Tbb:
            return "tbb";
        case Backend::Reference:
            return "reference";
    }
    return "?";
}

Backend resolveBackend(Backend backend, std::string* why) {
    if (backend != Backend::Auto) return backend;
    // OpenCL on a GPU is the fast path. On a CPU device (PoCL) the TBB bake is faster: it
    // filters candidates per particle and row, and measured 2x less CPU time than PoCL here
    // (docs/BENCHMARKS.md), so Auto takes it and says why.
    const OpenClStatus s = openClStatus();
    if (s.available && s.gpu) return Backend::OpenCl;
    if (why)
        *why = s.available ? "OpenCL device " + s.device + " is a CPU: the TBB bake is faster there"
                           : "no OpenCL device: " + s.reason;
    return Backend::Tbb;
}

namespace {

// The grid's bound from the particles' own box (one pass over them), refused beyond the limit
// before any backend allocates it.
void checkGridSize(std::span<const float> xyz, const KdeSettings& s) {
    if (!(s.maxBytes > 0) || xyz.size() < 3) return;
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (std::size_t i = 0; i + 2 < xyz.size(); i += 3)
        for (std::size_t a = 0; a < 3; ++a)
            lo[a] = std::min(lo[a], xyz[i + a]), hi[a] = std::max(hi[a], xyz[i + a]);
    const std::array<double, 3> span = {double(hi[0]) - lo[0], double(hi[1]) - lo[1],
                                        double(hi[2]) - lo[2]};
    const GridEstimate e =
        estimateGrid(double(xyz.size() / 3), span, s.radius, s.voxelSize, s.gradient);
    if (e.bytes <= s.maxBytes) return;
    char what[160];
    std::snprintf(what, sizeof what, "%.3g blocks of 8^3 voxels for %zu particles at r/h = %.3g",
                  e.blocks, xyz.size() / 3, s.radius / s.voxelSize);
    throw plume::Error("the grid would need up to " + formatBytes(e.bytes) + " (" + what +
                       "), more than the limit of " + formatBytes(s.maxBytes) + ": raise " +
                       s.limitFlag + " or coarsen --voxel");
}

}  // namespace

BakeOutcome bake(Backend backend, std::span<const float> xyz, const KdeSettings& settings) {
    BakeOutcome out;
    out.used = resolveBackend(backend);
    // The binned bake checks its exact candidate blocks and scratch; the others this bound.
    if (out.used != Backend::Tbb) checkGridSize(xyz, settings);  // resolveBackend never gives Auto
    switch (out.used) {
        case Backend::OpenCl: {
            const OpenClStatus s = openClStatus();
            if (!s.available)
                throw plume::Error("--backend opencl: no OpenCL device (" + s.reason + ")");
            out.device = "OpenCL: " + s.device + " (" + s.platform + ")";
            out.blocks = bakeOpenCl(xyz, settings, &out.skipped);
            break;
        }
        case Backend::Reference: {
            // The reference takes double triples; particles it cannot place are dropped the
            // way the binned backends drop them, so all three see the same input.
            std::vector<double> d;
            d.reserve(xyz.size());
            const double limit = double((1 << 20) - 2), blockSize = 8.0 * settings.voxelSize;
            auto placeable = [&](double v) { return std::abs(std::floor(v / blockSize)) < limit; };
            for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) {
                const double p[3] = {xyz[i], xyz[i + 1], xyz[i + 2]};
                if (!(placeable(p[0]) && placeable(p[1]) && placeable(p[2]))) {
                    ++out.skipped;
                    continue;
                }
                d.insert(d.end(), p, p + 3);
            }
            out.device = "CPU (float64 reference, one thread)";
            out.blocks = bakeReference(d, settings);
            break;
        }
        case Backend::Tbb:
        case Backend::Auto:
            out.used = Backend::Tbb;
            out.device =
                "CPU (TBB, " + std::to_string(tbb::info::default_concurrency()) + " threads)";
            out.blocks = bakeBinned(xyz, settings, &out.skipped);
            break;
    }
    return out;
}

}  // namespace plume::kernels
