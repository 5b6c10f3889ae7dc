// SPDX-License-Identifier: MIT
// Private to kernels/ and its tests: how the OpenCL KDE program was obtained. No OpenCL types.
#pragma once
#include <filesystem>
#include <string>

namespace plume::kernels::detail {

struct OpenClProgramInfo {
    std::string cacheKey;             ///< see programcache::key
    std::filesystem::path cacheFile;  ///< empty when no cache folder is known
    bool fromCache = false;           ///< loaded from cacheFile instead of built from source
    std::string cacheProblem;         ///< why a cached file was refused or not written ("" if none)
    double buildSeconds = 0;          ///< load or build, including the first kernel creation
};

/// Loads or builds the KDE program if it is not built yet, and says how it was obtained.
/// Throws plume::Error like bakeOpenCl when there is no device or the build fails.
OpenClProgramInfo openClProgram();

/// The bake's OpenCL build options (kernels/src/KdeOpenCl.cpp builds kde.cl with these).
inline constexpr const char* kKdeBuildOptions = "-cl-std=CL1.2";

struct OpenClCompileCheck {
    bool built = false;
    std::string status;   ///< clBuildProgram's status name
    std::string log;      ///< the driver's build log, warnings included
    std::string options;  ///< as passed to clBuildProgram
    std::string device;
};

/// Builds `source` (default: kernels/kde.cl) from source for the process's device with the
/// bake's options followed by `extraOptions` (e.g. "-Werror"), never through the program cache.
/// Throws plume::Error when there is no OpenCL device.
OpenClCompileCheck compileOpenClSource(const std::string& extraOptions,
                                       const char* source = nullptr);

/// Forgets the built program, so that the next bake loads or builds it again (cache tests).
void forgetOpenClProgram();

}  // namespace plume::kernels::detail
