// SPDX-License-Identifier: MIT
#include "ClRuntime.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>

#include "ProgramCache.h"
#include "plume/Error.h"

namespace plume::kernels::cl {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool deviceUsable(cl_device_id d) {
    cl_bool available = CL_FALSE, compiler = CL_FALSE;
    return clGetDeviceInfo(d, CL_DEVICE_AVAILABLE, sizeof available, &available, nullptr) ==
               CL_SUCCESS &&
           clGetDeviceInfo(d, CL_DEVICE_COMPILER_AVAILABLE, sizeof compiler, &compiler, nullptr) ==
               CL_SUCCESS &&
           available && compiler;
}

void discover(Runtime& rt) {
    const char* wanted = std::getenv("PLUME_CL_DEVICE");
    const std::string filter = wanted ? lower(wanted) : std::string();
    cl_uint platformCount = 0;
    cl_int status = clGetPlatformIDs(0, nullptr, &platformCount);
    if (status != CL_SUCCESS || platformCount == 0) {
        rt.status.reason = "no OpenCL platform (" + statusName(status) +
                           "); install an ICD such as pocl-opencl-icd";
        return;
    }
    std::vector<cl_platform_id> platforms(platformCount);
    clGetPlatformIDs(platformCount, platforms.data(), nullptr);
    std::vector<std::string> seen;
    for (cl_platform_id p : platforms) {
        cl_uint deviceCount = 0;
        if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &deviceCount) != CL_SUCCESS) continue;
        std::vector<cl_device_id> devices(deviceCount);
        clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, deviceCount, devices.data(), nullptr);
        for (cl_device_id d : devices) {
            const std::string name = deviceString(d, CL_DEVICE_NAME);
            seen.push_back(name);
            if (!filter.empty() && lower(name).find(filter) == std::string::npos) continue;
            if (!deviceUsable(d)) continue;
            rt.platform = p;
            rt.device = d;
            rt.status.device = name;
            rt.status.platform = platformString(p, CL_PLATFORM_NAME);
            cl_device_type type = 0;
            clGetDeviceInfo(d, CL_DEVICE_TYPE, sizeof type, &type, nullptr);
            rt.status.gpu = (type & (CL_DEVICE_TYPE_GPU | CL_DEVICE_TYPE_ACCELERATOR)) != 0;
            break;
        }
        if (rt.device) break;
    }
    if (!rt.device) {
        std::string list;
        for (const auto& s : seen) list += (list.empty() ? "" : ", ") + s;
        rt.status.reason = seen.empty() ? "no OpenCL device"
                           : filter.empty()
                               ? "no available OpenCL device with a compiler among: " + list
                               : "no OpenCL device matches PLUME_CL_DEVICE=" + std::string(wanted) +
                                     " among: " + list;
        return;
    }
    const cl_context_properties props[] = {CL_CONTEXT_PLATFORM,
                                           reinterpret_cast<cl_context_properties>(rt.platform), 0};
    rt.context = ClContext(clCreateContext(props, 1, &rt.device, nullptr, nullptr, &status));
    if (status != CL_SUCCESS) {
        rt.status.reason = "clCreateContext failed: " + statusName(status);
        return;
    }
    const char* profile = std::getenv("PLUME_CL_PROFILE");
    rt.profiling = profile && *profile && std::string(profile) != "0";
    rt.queue = ClQueue(clCreateCommandQueue(rt.context.get(), rt.device,
                                            rt.profiling ? CL_QUEUE_PROFILING_ENABLE : 0, &status));
    if (status != CL_SUCCESS) {
        rt.status.reason = "clCreateCommandQueue failed: " + statusName(status);
        return;
    }
    rt.status.available = true;
}

std::string buildLog(cl_program program, cl_device_id device) {
    std::size_t size = 0;
    clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &size);
    std::string log(size, '\0');
    if (size)
        clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, size, log.data(), nullptr);
    while (!log.empty() &&
           (log.back() == '\0' || std::isspace(static_cast<unsigned char>(log.back()))))
        log.pop_back();
    if (log.size() > 4000) log = log.substr(0, 4000) + "\n[... log cut]";
    return log;
}

std::vector<ClKernel> makeKernels(cl_program program, std::span<const char* const> names) {
    std::vector<ClKernel> kernels;
    for (const char* name : names) {
        cl_int status = CL_SUCCESS;
        ClKernel k(clCreateKernel(program, name, &status));
        check(status, (std::string("clCreateKernel(") + name + ")").c_str());
        kernels.push_back(std::move(k));
    }
    return kernels;
}

// The cached binary, or an empty program with info.cacheProblem saying why it was not usable.
Program loadCached(Runtime& rt, const std::string& options, std::span<const char* const> names,
                   detail::OpenClProgramInfo& info) {
    Program out;
    const auto bytes = programcache::readFile(info.cacheFile);
    if (!bytes) return out;  // no entry yet: not a problem
    std::string problem;
    const auto binary = programcache::decode(info.cacheKey, *bytes, &problem);
    if (!binary) {
        info.cacheProblem = "cached program " + info.cacheFile.string() + " refused: " + problem;
        return out;
    }
    const auto* data = reinterpret_cast<const unsigned char*>(binary->data());
    const std::size_t size = binary->size();
    cl_int binaryStatus = CL_SUCCESS, status = CL_SUCCESS;
    ClProgram program(clCreateProgramWithBinary(rt.context.get(), 1, &rt.device, &size, &data,
                                                &binaryStatus, &status));
    if (status != CL_SUCCESS || binaryStatus != CL_SUCCESS) {
        info.cacheProblem = "cached program refused by the driver: " +
                            statusName(status != CL_SUCCESS ? status : binaryStatus);
        return out;
    }
    status = clBuildProgram(program.get(), 1, &rt.device, options.c_str(), nullptr, nullptr);
    if (status != CL_SUCCESS) {
        info.cacheProblem = "cached program did not build: " + statusName(status);
        return out;
    }
    try {
        out.kernels = makeKernels(program.get(), names);
    } catch (const plume::Error& e) {
        info.cacheProblem = std::string("cached program unusable: ") + e.what();
        out.kernels.clear();
        return out;
    }
    out.program = std::move(program);
    return out;
}

void storeBinary(Runtime& rt, cl_program program, detail::OpenClProgramInfo& info) {
    std::size_t size = 0;
    if (clGetProgramInfo(program, CL_PROGRAM_BINARY_SIZES, sizeof size, &size, nullptr) !=
            CL_SUCCESS ||
        size == 0) {
        info.cacheProblem +=
            (info.cacheProblem.empty() ? "" : "; ") + std::string("driver gave no program binary");
        return;
    }
    std::string binary(size, '\0');
    unsigned char* ptr = reinterpret_cast<unsigned char*>(binary.data());
    if (clGetProgramInfo(program, CL_PROGRAM_BINARIES, sizeof ptr, &ptr, nullptr) != CL_SUCCESS) {
        info.cacheProblem +=
            (info.cacheProblem.empty() ? "" : "; ") + std::string("driver gave no program binary");
        return;
    }
    (void)rt;
    if (std::string why = programcache::writeAtomically(
            info.cacheFile, programcache::encode(info.cacheKey, binary));
        !why.empty())
        info.cacheProblem += (info.cacheProblem.empty() ? "" : "; ") + why;
}

}  // namespace

Runtime& runtime() {
    // Never destroyed: releasing OpenCL objects from a static destructor races the ICD's own
    // teardown at exit on some drivers; the process exit frees them.
    static Runtime* rt = [] {
        auto* r = new Runtime;
        try {
            discover(*r);
        } catch (const std::exception& e) {
            r->status.available = false;
            r->status.reason = e.what();
        }
        return r;
    }();
    return *rt;
}

Program buildProgram(Runtime& rt, std::string_view source, const std::string& options,
                     std::span<const char* const> kernelNames,
                     const std::function<void(const std::vector<ClKernel>&)>& warmUp) {
    const auto start = std::chrono::steady_clock::now();
    detail::OpenClProgramInfo info;
    info.cacheKey = programcache::key(source, options, rt.status.device,
                                      deviceString(rt.device, CL_DRIVER_VERSION),
                                      platformString(rt.platform, CL_PLATFORM_VERSION));
    if (const auto dir = programcache::directory(); !dir.empty())
        info.cacheFile = dir / programcache::fileName(info.cacheKey);

    Program out;
    if (!info.cacheFile.empty()) out = loadCached(rt, options, kernelNames, info);
    if (out.program) {
        info.fromCache = true;
    } else {
        const char* text = source.data();
        const std::size_t length = source.size();
        cl_int status = CL_SUCCESS;
        ClProgram program(clCreateProgramWithSource(rt.context.get(), 1, &text, &length, &status));
        check(status, "clCreateProgramWithSource");
        status = clBuildProgram(program.get(), 1, &rt.device, options.c_str(), nullptr, nullptr);
        if (status != CL_SUCCESS)
            throw plume::Error("OpenCL: clBuildProgram failed: " + statusName(status) + " on " +
                               rt.status.device + ":\n" + buildLog(program.get(), rt.device));
        out.kernels = makeKernels(program.get(), kernelNames);
        if (warmUp) warmUp(out.kernels);
        if (!info.cacheFile.empty()) storeBinary(rt, program.get(), info);
        out.program = std::move(program);
    }
    info.buildSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.info = std::move(info);
    return out;
}

detail::OpenClCompileCheck compileFromSource(Runtime& rt, std::string_view source,
                                             const std::string& options) {
    const char* text = source.data();
    const std::size_t length = source.size();
    cl_int status = CL_SUCCESS;
    ClProgram program(clCreateProgramWithSource(rt.context.get(), 1, &text, &length, &status));
    check(status, "clCreateProgramWithSource");
    detail::OpenClCompileCheck out;
    out.options = options;
    out.device = rt.status.device;
    status = clBuildProgram(program.get(), 1, &rt.device, options.c_str(), nullptr, nullptr);
    out.built = status == CL_SUCCESS;
    out.status = statusName(status);
    out.log = buildLog(program.get(), rt.device);
    return out;
}

}  // namespace plume::kernels::cl
