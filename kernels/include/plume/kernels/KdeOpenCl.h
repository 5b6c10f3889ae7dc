// SPDX-License-Identifier: MIT
// The OpenCL bake of eq. 1 and 2 (the fast path). No OpenCL headers here: the device, its
// queue and the compiled program live inside plume_kernels.
#pragma once
#include <cstddef>
#include <span>
#include <string>

#include "plume/kernels/Kde.h"

namespace plume::kernels {

struct OpenClStatus {
    bool available = false;
    std::string device;
    std::string platform;
    std::string reason;
    bool gpu = false;  ///< a GPU or accelerator (not a CPU device such as PoCL's pthread)
};

/// Finds the first OpenCL device (env PLUME_CL_DEVICE=substring selects by name); cached after the
/// first call; never throws.
OpenClStatus openClStatus();

/// Same contract and output as bakeBinned (same KdeBlocks, blocks only with density > 0,
/// deterministic, independent of work-group scheduling). Throws plume::Error naming the reason when
/// no OpenCL device is available or a build/enqueue fails.
KdeBlocks bakeOpenCl(std::span<const float> xyz, const KdeSettings& settings,
                     std::size_t* skipped = nullptr);

}  // namespace plume::kernels
