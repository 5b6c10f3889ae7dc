// SPDX-License-Identifier: MIT
// kernels/src/ClShared.h, the host/device contract, compiled by both sides: a kernel built from
// its text (with -Werror) packs, unpacks and hashes leaf keys and computes the layouts on the
// OpenCL device, and the C++ side must give the same numbers; and the KDE kernels' parameters,
// as the device compiler reports them, are the shared argument list in its order.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "ClRuntime.h"
#include "ClShared.h"
#include "KdeOpenClSource.h"
#include "OpenClBins.h"
#include "plume/kernels/KdeOpenCl.h"

using namespace plume::kernels;
namespace sh = plume::kernels::shared;

namespace {

#define PLUME_REQUIRE_DEVICE()                                        \
    do {                                                              \
        const OpenClStatus st = openClStatus();                       \
        if (!st.available) {                                          \
            const char* allow = std::getenv("PLUME_ALLOW_NO_OPENCL"); \
            if (allow && std::string(allow) == "1")                   \
                GTEST_SKIP() << "no OpenCL device: " << st.reason;    \
            FAIL() << "no OpenCL device: " << st.reason               \
                   << " (PLUME_ALLOW_NO_OPENCL=1 skips instead)";     \
        }                                                             \
    } while (0)

// Built after ClShared.h's text, like kde.cl. Item i hashes into a table of 1 + i % 32 bits.
const char* const kContractKernel = R"(
kernel void sharedContract(global const long4* leaves, global ulong* keys, global int4* unpacked,
                           global uint* slots, global int* inRange, global uint* layout) {
    const uint i = get_global_id(0);
    const long4 l = leaves[i];
    inRange[i] = plume_leaf_in_range(l.x, l.y, l.z) ? 1 : 0;
    const ulong key = plume_pack_leaf(l.x, l.y, l.z);
    keys[i] = key;
    unpacked[i] = (int4)(plume_unpack_leaf(key, 0), plume_unpack_leaf(key, 1),
                         plume_unpack_leaf(key, 2), 0);
    slots[i] = plume_leaf_slot(key, 1u + i % 32u);
    const uint K = (l.z & 1) ? 8u : 4u;
    layout[2 * i] = plume_cell_range_start((uint)(l.x & 1023), (uint)(l.y & 63), K);
    layout[2 * i + 1] = (uint)plume_leaf_voxel((int)(l.x & 7), (int)(l.y & 7), (int)(l.z & 7));
}
)";

cl::ClProgram buildOrFail(cl::Runtime& rt, const std::string& source, const std::string& options) {
    const char* text = source.c_str();
    const std::size_t length = source.size();
    cl_int status = CL_SUCCESS;
    cl::ClProgram program(clCreateProgramWithSource(rt.context.get(), 1, &text, &length, &status));
    cl::check(status, "clCreateProgramWithSource");
    status = clBuildProgram(program.get(), 1, &rt.device, options.c_str(), nullptr, nullptr);
    if (status != CL_SUCCESS) {
        std::size_t n = 0;
        clGetProgramBuildInfo(program.get(), rt.device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n);
        std::string log(n, '\0');
        clGetProgramBuildInfo(program.get(), rt.device, CL_PROGRAM_BUILD_LOG, n, log.data(),
                              nullptr);
        ADD_FAILURE() << "build with '" << options << "' failed: " << cl::statusName(status) << "\n"
                      << log;
        return {};
    }
    return program;
}

template <typename T>
cl::ClBuffer buffer(cl::Runtime& rt, std::vector<T>& v, cl_mem_flags flags) {
    cl_int status = CL_SUCCESS;
    cl::ClBuffer b(clCreateBuffer(rt.context.get(), flags | CL_MEM_COPY_HOST_PTR,
                                  v.size() * sizeof(T), v.data(), &status));
    cl::check(status, "clCreateBuffer");
    return b;
}

template <typename T>
void readBack(cl::Runtime& rt, const cl::ClBuffer& b, std::vector<T>& v) {
    cl::check(clEnqueueReadBuffer(rt.queue.get(), b.get(), CL_TRUE, 0, v.size() * sizeof(T),
                                  v.data(), 0, nullptr, nullptr),
              "clEnqueueReadBuffer");
}

// Leaves at the edges of the keyable range, around 0, random ones, and some beyond the range.
std::vector<cl_long4> probeLeaves() {
    constexpr std::int64_t B = PLUME_LEAF_KEY_BIAS;
    std::vector<cl_long4> out;
    const std::int64_t edges[] = {-B, -B + 1, -2, -1, 0, 1, 2, 7, 8, B - 2, B - 1};
    for (std::int64_t x : edges)
        for (std::int64_t y : edges)
            for (std::int64_t z : {-B, std::int64_t(-1), std::int64_t(0), B - 1})
                out.push_back({{x, y, z, 0}});
    std::mt19937_64 rng(18);
    std::uniform_int_distribution<std::int64_t> inside(-B, B - 1), outside(-4 * B, 4 * B);
    for (int i = 0; i < 4000; ++i) out.push_back({{inside(rng), inside(rng), inside(rng), 0}});
    for (std::int64_t bad : {-B - 1, B, B + 1, std::int64_t(1) << 40})
        out.push_back({{bad, 0, 0, 0}}), out.push_back({{0, bad, 0, 0}}),
            out.push_back({{0, 0, bad, 0}});
    for (int i = 0; i < 500; ++i) out.push_back({{outside(rng), outside(rng), outside(rng), 0}});
    return out;
}

}  // namespace

TEST(ClShared, TheDeviceAndTheHostPackHashAndLayOutAlike) {
    PLUME_REQUIRE_DEVICE();
    cl::Runtime& rt = cl::runtime();
    std::lock_guard lock(rt.mutex);
    const cl::ClProgram program = buildOrFail(
        rt, std::string(detail::kClSharedSource) + kContractKernel, "-cl-std=CL1.2 -Werror");
    ASSERT_TRUE(program);
    cl_int status = CL_SUCCESS;
    const cl::ClKernel kernel(clCreateKernel(program.get(), "sharedContract", &status));
    cl::check(status, "clCreateKernel");

    std::vector<cl_long4> leaves = probeLeaves();
    const std::size_t n = leaves.size();
    std::vector<cl_ulong> keys(n);
    std::vector<cl_int4> unpacked(n);
    std::vector<cl_uint> slots(n), layout(2 * n);
    std::vector<cl_int> inRange(n);
    const cl::ClBuffer bLeaves = buffer(rt, leaves, CL_MEM_READ_ONLY),
                       bKeys = buffer(rt, keys, CL_MEM_WRITE_ONLY),
                       bUnpacked = buffer(rt, unpacked, CL_MEM_WRITE_ONLY),
                       bSlots = buffer(rt, slots, CL_MEM_WRITE_ONLY),
                       bInRange = buffer(rt, inRange, CL_MEM_WRITE_ONLY),
                       bLayout = buffer(rt, layout, CL_MEM_WRITE_ONLY);
    const cl_mem args[] = {bLeaves.get(), bKeys.get(),    bUnpacked.get(),
                           bSlots.get(),  bInRange.get(), bLayout.get()};
    for (cl_uint a = 0; a < 6; ++a)
        cl::check(clSetKernelArg(kernel.get(), a, sizeof(cl_mem), &args[a]), "clSetKernelArg");
    cl::check(clEnqueueNDRangeKernel(rt.queue.get(), kernel.get(), 1, nullptr, &n, nullptr, 0,
                                     nullptr, nullptr),
              "clEnqueueNDRangeKernel");
    readBack(rt, bKeys, keys), readBack(rt, bUnpacked, unpacked), readBack(rt, bSlots, slots);
    readBack(rt, bInRange, inRange), readBack(rt, bLayout, layout);

    std::size_t keyed = 0, refused = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const std::int64_t x = leaves[i].s[0], y = leaves[i].s[1], z = leaves[i].s[2];
        const bool in = sh::plume_leaf_in_range(x, y, z);
        ASSERT_EQ(inRange[i] != 0, in) << x << " " << y << " " << z;
        const auto K = (z & 1) ? 8u : 4u;
        EXPECT_EQ(layout[2 * i],
                  sh::plume_cell_range_start(std::uint32_t(x & 1023), std::uint32_t(y & 63), K));
        EXPECT_EQ(layout[2 * i + 1],
                  std::uint32_t(sh::plume_leaf_voxel(int(x & 7), int(y & 7), int(z & 7))));
        if (!in) {
            ++refused;
            continue;
        }
        ++keyed;
        const std::uint64_t key = sh::plume_pack_leaf(x, y, z);
        ASSERT_EQ(keys[i], key) << x << " " << y << " " << z;
        // The OpenCL bake's host half keys its table with the same function.
        ASSERT_EQ(clbake::unpackLeaf(key),
                  (std::array<std::int32_t, 3>{std::int32_t(x), std::int32_t(y), std::int32_t(z)}));
        EXPECT_EQ(unpacked[i].s[0], x);
        EXPECT_EQ(unpacked[i].s[1], y);
        EXPECT_EQ(unpacked[i].s[2], z);
        const std::uint32_t bits = 1u + std::uint32_t(i % 32);
        ASSERT_EQ(slots[i], sh::plume_leaf_slot(key, bits)) << "key " << key << " bits " << bits;
        EXPECT_LT(std::uint64_t(slots[i]), std::uint64_t(1) << bits);
        EXPECT_NE(key, std::uint64_t(PLUME_LEAF_KEY_EMPTY));
    }
    EXPECT_GT(keyed, 4000u);
    EXPECT_GT(refused, 500u);
}

// What kde.cl declares, read back from the device compiler: the count, the names in order and
// global buffers where the shared list says BUFFER. A parameter added to kde.cl by hand, or
// moved, fails here (and setArg<KdeArg::...> sets arguments by these names).
TEST(ClShared, KdeKernelParametersAreTheSharedArgumentList) {
    PLUME_REQUIRE_DEVICE();
    cl::Runtime& rt = cl::runtime();
    std::lock_guard lock(rt.mutex);
    const cl::ClProgram program =
        buildOrFail(rt, detail::kdeProgramSource(),
                    std::string(detail::kKdeBuildOptions) + " -cl-kernel-arg-info -Werror");
    ASSERT_TRUE(program);
    for (const char* name : {"kdeDensity", "kdeDensityGradient"}) {
        cl_int status = CL_SUCCESS;
        const cl::ClKernel kernel(clCreateKernel(program.get(), name, &status));
        cl::check(status, "clCreateKernel");
        cl_uint count = 0;
        cl::check(clGetKernelInfo(kernel.get(), CL_KERNEL_NUM_ARGS, sizeof count, &count, nullptr),
                  "clGetKernelInfo");
        ASSERT_EQ(count, cl_uint(PLUME_KDE_ARGUMENT_COUNT)) << name;
        for (cl_uint a = 0; a < count; ++a) {
            char argName[64] = {};
            cl::check(clGetKernelArgInfo(kernel.get(), a, CL_KERNEL_ARG_NAME, sizeof argName,
                                         argName, nullptr),
                      "clGetKernelArgInfo(name)");
            EXPECT_STREQ(argName, sh::kKdeArgumentNames[a]) << name << " argument " << a;
            cl_kernel_arg_address_qualifier q = 0;
            cl::check(clGetKernelArgInfo(kernel.get(), a, CL_KERNEL_ARG_ADDRESS_QUALIFIER, sizeof q,
                                         &q, nullptr),
                      "clGetKernelArgInfo(address)");
            EXPECT_EQ(q == CL_KERNEL_ARG_ADDRESS_GLOBAL, sh::kKdeArgumentIsBuffer[a])
                << name << " " << argName;
        }
    }
}
