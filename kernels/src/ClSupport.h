// SPDX-License-Identifier: MIT
// Private to kernels/: the OpenCL C API behind one move-only owner per handle type, and a check
// that turns a failed call into a plume::Error naming the call and the status.
#pragma once
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>

#include <string>
#include <utility>

namespace plume::kernels::cl {

/// "CL_OUT_OF_RESOURCES" for -5, "status -1234" for codes it does not know.
std::string statusName(cl_int status);

/// Throws plume::Error("OpenCL: <call> failed: <status name>") unless status is CL_SUCCESS.
void check(cl_int status, const char* call);

/// Owns one reference to an OpenCL object: copy deleted, move noexcept, released on destruction.
template <typename T, cl_int(CL_API_CALL* Release)(T)>
class Handle {
  public:
    Handle() noexcept = default;
    explicit Handle(T h) noexcept : mHandle(h) {}
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& o) noexcept : mHandle(std::exchange(o.mHandle, nullptr)) {}
    Handle& operator=(Handle&& o) noexcept {
        if (this != &o) {
            reset();
            mHandle = std::exchange(o.mHandle, nullptr);
        }
        return *this;
    }
    ~Handle() { reset(); }

    T get() const noexcept { return mHandle; }
    explicit operator bool() const noexcept { return mHandle != nullptr; }
    void reset() noexcept {
        if (mHandle) Release(mHandle);
        mHandle = nullptr;
    }

  private:
    T mHandle = nullptr;
};

using ClContext = Handle<cl_context, clReleaseContext>;
using ClQueue = Handle<cl_command_queue, clReleaseCommandQueue>;
using ClProgram = Handle<cl_program, clReleaseProgram>;
using ClKernel = Handle<cl_kernel, clReleaseKernel>;
using ClBuffer = Handle<cl_mem, clReleaseMemObject>;
using ClEvent = Handle<cl_event, clReleaseEvent>;

/// A string-valued device or platform query ("" when the query fails).
std::string deviceString(cl_device_id device, cl_device_info what);
std::string platformString(cl_platform_id platform, cl_platform_info what);

}  // namespace plume::kernels::cl
