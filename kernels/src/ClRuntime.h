// SPDX-License-Identifier: MIT
// Private to kernels/: the one OpenCL device Plume uses (found once, kept for the process) and
// programs built for it through the on-disk binary cache.
#pragma once
#include <functional>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "ClSupport.h"
#include "KdeOpenClDetail.h"
#include "plume/kernels/KdeOpenCl.h"

namespace plume::kernels::cl {

struct Runtime {
    OpenClStatus status;
    cl_platform_id platform = nullptr;
    cl_device_id device = nullptr;
    ClContext context;
    ClQueue queue;
    bool profiling = false;  ///< queue made with CL_QUEUE_PROFILING_ENABLE (PLUME_CL_PROFILE=1)
    std::mutex mutex;        ///< one user of the queue and of the programs at a time
};

/// The process's device, found on the first call; never throws (status says what is missing).
Runtime& runtime();

struct Program {
    ClProgram program;
    std::vector<ClKernel> kernels;  ///< in the order of the names asked for
    detail::OpenClProgramInfo info;
};

/// Loads `source` built with `options` from the program cache, or builds it and stores the
/// binary there. A cached file that is corrupt, foreign or refused by the driver is replaced by
/// a fresh build. `warmUp`, if given, runs the kernels once before the binary is taken (PoCL
/// compiles a kernel for its work-group size at the first launch and then includes that in the
/// binary). Throws plume::Error with the build log when the source does not build. Call with
/// rt.mutex held.
Program buildProgram(Runtime& rt, std::string_view source, const std::string& options,
                     std::span<const char* const> kernelNames,
                     const std::function<void(const std::vector<ClKernel>&)>& warmUp = {});

/// Builds `source` with `options` from source, never through the program cache, and returns
/// whether it built and the driver's build log (warnings included). Call with rt.mutex held.
detail::OpenClCompileCheck compileFromSource(Runtime& rt, std::string_view source,
                                             const std::string& options);

}  // namespace plume::kernels::cl
