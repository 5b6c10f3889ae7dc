// SPDX-License-Identifier: MIT
// One entry point for the three KDE backends, which give one answer (within 1e-5 max rho).
#pragma once
#include <span>
#include <string>
#include <string_view>

#include "plume/kernels/Kde.h"

namespace plume::kernels {

enum class Backend {
    Auto,       ///< OpenCL on a GPU device, else TBB (faster than OpenCL on a CPU device)
    OpenCl,     ///< kernels/kde.cl on the first OpenCL device (PoCL on a CPU); fails loudly
    Tbb,        ///< the C++/TBB binned bake
    Reference,  ///< float64 scatter: slow, for tests and the accuracy study
};

/// "auto", "opencl", "tbb", "reference". Throws plume::Error listing the choices.
Backend parseBackend(std::string_view name);
const char* backendName(Backend b) noexcept;

struct BakeOutcome {
    KdeBlocks blocks;
    Backend used = Backend::Tbb;
    std::string device;       ///< "OpenCL: <device>" or "CPU (TBB, N threads)"
    std::size_t skipped = 0;  ///< particles no grid can place (beyond +-2^23 voxels)
};

/// Bakes with `backend`; Auto resolves to the fastest available. Throws plume::Error when the
/// backend asked for explicitly is not available (no silent fallback).
BakeOutcome bake(Backend backend, std::span<const float> xyz, const KdeSettings& settings);

/// What Auto resolves to on this machine, with the reason (e.g. why OpenCL is unavailable).
Backend resolveBackend(Backend backend, std::string* why = nullptr);

}  // namespace plume::kernels
