// SPDX-License-Identifier: MIT
#include "ClSupport.h"

#include <vector>

#include "plume/Error.h"

namespace plume::kernels::cl {

std::string statusName(cl_int status) {
    switch (status) {
#define PLUME_CL_STATUS(name) \
    case name:                \
        return #name;
        PLUME_CL_STATUS(CL_SUCCESS)
        PLUME_CL_STATUS(CL_DEVICE_NOT_FOUND)
        PLUME_CL_STATUS(CL_DEVICE_NOT_AVAILABLE)
        PLUME_CL_STATUS(CL_COMPILER_NOT_AVAILABLE)
        PLUME_CL_STATUS(CL_MEM_OBJECT_ALLOCATION_FAILURE)
        PLUME_CL_STATUS(CL_OUT_OF_RESOURCES)
        PLUME_CL_STATUS(CL_OUT_OF_HOST_MEMORY)
        PLUME_CL_STATUS(CL_PROFILING_INFO_NOT_AVAILABLE)
        PLUME_CL_STATUS(CL_MEM_COPY_OVERLAP)
        PLUME_CL_STATUS(CL_IMAGE_FORMAT_MISMATCH)
        PLUME_CL_STATUS(CL_IMAGE_FORMAT_NOT_SUPPORTED)
        PLUME_CL_STATUS(CL_BUILD_PROGRAM_FAILURE)
        PLUME_CL_STATUS(CL_MAP_FAILURE)
        PLUME_CL_STATUS(CL_MISALIGNED_SUB_BUFFER_OFFSET)
        PLUME_CL_STATUS(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
        PLUME_CL_STATUS(CL_COMPILE_PROGRAM_FAILURE)
        PLUME_CL_STATUS(CL_LINKER_NOT_AVAILABLE)
        PLUME_CL_STATUS(CL_LINK_PROGRAM_FAILURE)
        PLUME_CL_STATUS(CL_DEVICE_PARTITION_FAILED)
        PLUME_CL_STATUS(CL_KERNEL_ARG_INFO_NOT_AVAILABLE)
        PLUME_CL_STATUS(CL_INVALID_VALUE)
        PLUME_CL_STATUS(CL_INVALID_DEVICE_TYPE)
        PLUME_CL_STATUS(CL_INVALID_PLATFORM)
        PLUME_CL_STATUS(CL_INVALID_DEVICE)
        PLUME_CL_STATUS(CL_INVALID_CONTEXT)
        PLUME_CL_STATUS(CL_INVALID_QUEUE_PROPERTIES)
        PLUME_CL_STATUS(CL_INVALID_COMMAND_QUEUE)
        PLUME_CL_STATUS(CL_INVALID_HOST_PTR)
        PLUME_CL_STATUS(CL_INVALID_MEM_OBJECT)
        PLUME_CL_STATUS(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR)
        PLUME_CL_STATUS(CL_INVALID_IMAGE_SIZE)
        PLUME_CL_STATUS(CL_INVALID_SAMPLER)
        PLUME_CL_STATUS(CL_INVALID_BINARY)
        PLUME_CL_STATUS(CL_INVALID_BUILD_OPTIONS)
        PLUME_CL_STATUS(CL_INVALID_PROGRAM)
        PLUME_CL_STATUS(CL_INVALID_PROGRAM_EXECUTABLE)
        PLUME_CL_STATUS(CL_INVALID_KERNEL_NAME)
        PLUME_CL_STATUS(CL_INVALID_KERNEL_DEFINITION)
        PLUME_CL_STATUS(CL_INVALID_KERNEL)
        PLUME_CL_STATUS(CL_INVALID_ARG_INDEX)
        PLUME_CL_STATUS(CL_INVALID_ARG_VALUE)
        PLUME_CL_STATUS(CL_INVALID_ARG_SIZE)
        PLUME_CL_STATUS(CL_INVALID_KERNEL_ARGS)
        PLUME_CL_STATUS(CL_INVALID_WORK_DIMENSION)
        PLUME_CL_STATUS(CL_INVALID_WORK_GROUP_SIZE)
        PLUME_CL_STATUS(CL_INVALID_WORK_ITEM_SIZE)
        PLUME_CL_STATUS(CL_INVALID_GLOBAL_OFFSET)
        PLUME_CL_STATUS(CL_INVALID_EVENT_WAIT_LIST)
        PLUME_CL_STATUS(CL_INVALID_EVENT)
        PLUME_CL_STATUS(CL_INVALID_OPERATION)
        PLUME_CL_STATUS(CL_INVALID_GL_OBJECT)
        PLUME_CL_STATUS(CL_INVALID_BUFFER_SIZE)
        PLUME_CL_STATUS(CL_INVALID_MIP_LEVEL)
        PLUME_CL_STATUS(CL_INVALID_GLOBAL_WORK_SIZE)
        PLUME_CL_STATUS(CL_INVALID_PROPERTY)
        PLUME_CL_STATUS(CL_INVALID_IMAGE_DESCRIPTOR)
        PLUME_CL_STATUS(CL_INVALID_COMPILER_OPTIONS)
        PLUME_CL_STATUS(CL_INVALID_LINKER_OPTIONS)
        PLUME_CL_STATUS(CL_INVALID_DEVICE_PARTITION_COUNT)
#undef PLUME_CL_STATUS
        case -1001:
            return "CL_PLATFORM_NOT_FOUND_KHR";
        default:
            return "status " + std::to_string(status);
    }
}

void check(cl_int status, const char* call) {
    if (status != CL_SUCCESS)
        throw plume::Error(std::string("OpenCL: ") + call + " failed: " + statusName(status));
}

std::string deviceString(cl_device_id device, cl_device_info what) {
    std::size_t size = 0;
    if (clGetDeviceInfo(device, what, 0, nullptr, &size) != CL_SUCCESS || size == 0) return {};
    std::vector<char> text(size);
    if (clGetDeviceInfo(device, what, size, text.data(), nullptr) != CL_SUCCESS) return {};
    return std::string(text.data());
}

std::string platformString(cl_platform_id platform, cl_platform_info what) {
    std::size_t size = 0;
    if (clGetPlatformInfo(platform, what, 0, nullptr, &size) != CL_SUCCESS || size == 0) return {};
    std::vector<char> text(size);
    if (clGetPlatformInfo(platform, what, size, text.data(), nullptr) != CL_SUCCESS) return {};
    return std::string(text.data());
}

}  // namespace plume::kernels::cl
