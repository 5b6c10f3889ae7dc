// SPDX-License-Identifier: MIT
// The OpenCL bake. The host bins the particles (OpenClBins.cpp), kde.cl gathers every voxel of
// every candidate leaf, and the host keeps the leaves with density > 0, in ascending origin
// order like bakeBinned. Every voxel sums its particles in an order fixed by the binning, so the
// result is the same whatever the scheduling.
#include "plume/kernels/KdeOpenCl.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <sys/resource.h>

#include "ClRuntime.h"
#include "ClShared.h"
#include "KdeOpenClSource.h"
#include "OpenClBins.h"
#include "plume/Error.h"

namespace plume::kernels {

namespace {

using cl::check;
using clbake::Bins;
using clbake::HostArray;

// Work-group: the 8 sub-blocks of one leaf, which share its neighbourhood in cache (1 and 32
// measured no different).
constexpr std::size_t kWorkGroup = 8;
constexpr std::size_t kMaxLeavesPerLaunch = 16384;  // 128 MiB of output with the gradient

constexpr const char* kKernelNames[] = {"kdeDensity", "kdeDensityGradient"};

// The kernels' arguments by name (ClShared.h's PLUME_KDE_ARGUMENTS, from which kde.cl declares
// them): setArg<KdeArg::bits>(k, v) compiles only when v has that argument's host type.
using shared::KdeArg;
template <KdeArg A>
struct ArgType;
#define PLUME_HOST_TYPE_uint cl_uint
#define PLUME_HOST_TYPE_int cl_int
#define PLUME_HOST_TYPE_int4 cl_int4
#define PLUME_HOST_TYPE_float cl_float
#define PLUME_HOST_BUFFER(name, type) \
    template <>                       \
    struct ArgType<KdeArg::name> {    \
        using T = cl_mem;             \
    };
#define PLUME_HOST_VALUE(name, type)      \
    template <>                           \
    struct ArgType<KdeArg::name> {        \
        using T = PLUME_HOST_TYPE_##type; \
    };
PLUME_KDE_ARGUMENTS(PLUME_HOST_BUFFER, PLUME_HOST_VALUE, )
#undef PLUME_HOST_BUFFER
#undef PLUME_HOST_VALUE
static_assert(sizeof(cl_int4) == 16 && sizeof(cl_ulong) == sizeof(shared::plume_u64) &&
              sizeof(cl_float4) == PLUME_KDE_PARTICLE_FLOATS * sizeof(float) &&
              KdeBlocks::kVoxels == PLUME_LEAF_DIM * PLUME_LEAF_DIM * PLUME_LEAF_DIM);

template <KdeArg A, typename V>
void setArg(cl_kernel k, const V& value) {
    static_assert(std::is_same_v<V, typename ArgType<A>::T>,
                  "not the type of this kde.cl argument (ClShared.h)");
    check(clSetKernelArg(k, static_cast<cl_uint>(A), sizeof(V), &value), "clSetKernelArg");
}

// The KDE program of the runtime, built on first use (rt.mutex held). Never destroyed, like the
// runtime itself (see cl::runtime()).
std::optional<cl::Program>& kdeProgram() {
    static auto* program = new std::optional<cl::Program>;
    return *program;
}

// Empty launches of each kernel at the bake's work-group size (no leaves: nothing is read or
// written), one small and one large: PoCL compiles a separate work-group function for grids
// past some size ("smallgrid" or not), at the first launch of each kind.
void warmUp(cl::Runtime& rt, const std::vector<cl::ClKernel>& kernels) {
    cl_int status = CL_SUCCESS;
    const cl::ClBuffer dummy(
        clCreateBuffer(rt.context.get(), CL_MEM_READ_WRITE, 64, nullptr, &status));
    check(status, "clCreateBuffer");
    const cl_mem m = dummy.get();
    for (const auto& kernel : kernels) {
        const cl_kernel k = kernel.get();
        // Every buffer the dummy, every value zero (leafCount 0: no work-item reads anything).
#define PLUME_WARM_BUFFER(name, type) setArg<KdeArg::name>(k, m);
#define PLUME_WARM_VALUE(name, type) setArg<KdeArg::name>(k, ArgType<KdeArg::name>::T{});
        PLUME_KDE_ARGUMENTS(PLUME_WARM_BUFFER, PLUME_WARM_VALUE, )
#undef PLUME_WARM_BUFFER
#undef PLUME_WARM_VALUE
        setArg<KdeArg::K>(k, cl_int(4));
        setArg<KdeArg::R>(k, cl_float(1));
        for (const std::size_t global : {kWorkGroup, std::size_t(1) << 20})
            check(clEnqueueNDRangeKernel(rt.queue.get(), k, 1, nullptr, &global, &kWorkGroup, 0,
                                         nullptr, nullptr),
                  "clEnqueueNDRangeKernel(warm-up)");
    }
    check(clFinish(rt.queue.get()), "clFinish");
}

cl::Program& ensureProgram(cl::Runtime& rt) {
    auto& program = kdeProgram();
    if (!program)
        program =
            cl::buildProgram(rt, detail::kdeProgramSource(), detail::kKdeBuildOptions, kKernelNames,
                             [&rt](const std::vector<cl::ClKernel>& k) { warmUp(rt, k); });
    return *program;
}

cl::Runtime& availableRuntime(const char* who) {
    cl::Runtime& rt = cl::runtime();
    if (!rt.status.available)
        throw plume::Error(std::string(who) + ": no OpenCL device: " + rt.status.reason);
    return rt;
}

template <typename T>
cl::ClBuffer hostBuffer(cl::Runtime& rt, cl_mem_flags flags, T* data, std::size_t bytes) {
    cl_int status = CL_SUCCESS;
    cl::ClBuffer b(clCreateBuffer(rt.context.get(), flags, bytes,
                                  const_cast<std::remove_const_t<T>*>(data), &status));
    check(status, "clCreateBuffer");
    return b;
}

// Wall and process CPU time per phase, for PLUME_CL_PROFILE=1 (CPU time is the steadier figure
// when other work shares the cores).
struct Clock {
    using C = std::chrono::steady_clock;
    C::time_point t = C::now();
    double cpu = cpuMs();
    std::string report;
    static double cpuMs() {
        rusage u{};
        getrusage(RUSAGE_SELF, &u);
        return (double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 +
                double(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3);
    }
    double lap(const char* what = nullptr) {
        const auto now = C::now();
        const double ms = std::chrono::duration<double, std::milli>(now - t).count(), c = cpuMs();
        if (what) {
            char line[96];
            std::snprintf(line, sizeof line, " %s %.1f ms (cpu %.1f)", what, ms, c - cpu);
            report += line;
        }
        t = now, cpu = c;
        return ms;
    }
};

}  // namespace

OpenClStatus openClStatus() {
    return cl::runtime().status;
}

namespace detail {

const std::string& kdeProgramSource() {
    static const std::string source =
        std::string(kClSharedSource) + "\n#line 1 \"kde.cl\"\n" + kKdeClSource;
    return source;
}

OpenClProgramInfo openClProgram() {
    cl::Runtime& rt = availableRuntime("openClProgram");
    std::lock_guard lock(rt.mutex);
    return ensureProgram(rt).info;
}

OpenClCompileCheck compileOpenClSource(const std::string& extraOptions, const char* source) {
    cl::Runtime& rt = availableRuntime("compileOpenClSource");
    std::lock_guard lock(rt.mutex);
    std::string options = kKdeBuildOptions;
    if (!extraOptions.empty()) options += " " + extraOptions;
    return cl::compileFromSource(rt, source ? std::string(source) : kdeProgramSource(), options);
}

void forgetOpenClProgram() {
    cl::Runtime& rt = cl::runtime();
    std::lock_guard lock(rt.mutex);
    kdeProgram().reset();
}

}  // namespace detail

KdeBlocks bakeOpenCl(std::span<const float> xyz, const KdeSettings& s, std::size_t* skipped) {
    if (!(s.radius > 0) || !(s.voxelSize > 0))
        throw plume::Error("bakeOpenCl: radius and voxel size must be positive");
    cl::Runtime& rt = availableRuntime("bakeOpenCl");
    const bool profile = rt.profiling;
    Clock clock;
    const double h = s.voxelSize, R = s.radius / h;
    // Cells of 1 voxel for small R, 2 for larger: finer cells waste fewer interactions but cost
    // more column ranges (modelled and measured: 1 is faster at R = 4, 2 at R = 8).
    const int cellsPerAxis = R < 7 ? 8 : 4;
    Bins bins = clbake::binParticles(xyz, h, cellsPerAxis);
    if (skipped) *skipped = bins.skipped;
    KdeBlocks out;
    if (bins.leaves.empty()) return out;
    clock.lap("bin");
    const auto candidates = clbake::candidateLeaves(bins, R);
    std::vector<cl_int4> leafCoords(candidates.size());
    for (std::size_t c = 0; c < candidates.size(); ++c)
        leafCoords[c] = cl_int4{{candidates[c][0], candidates[c][1], candidates[c][2], 0}};
    clock.lap("candidates");

    std::lock_guard lock(rt.mutex);
    cl::Program& program = ensureProgram(rt);
    cl_kernel kernel = program.kernels[s.gradient ? 1 : 0].get();
    clock.lap("program");

    constexpr cl_mem_flags kIn = CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR;
    const auto particles = hostBuffer(rt, kIn, bins.particles.data(), bins.particles.bytes());
    const auto cellRange = hostBuffer(rt, kIn, bins.cellRange.data(), bins.cellRange.size() * 4);
    const auto keys = hostBuffer(rt, kIn, bins.table.keys().data(), bins.table.keys().size() * 8);
    const auto slots =
        hostBuffer(rt, kIn, bins.table.values().data(), bins.table.values().size() * 4);
    const auto leaves = hostBuffer(rt, kIn, leafCoords.data(), leafCoords.size() * sizeof(cl_int4));
    const cl_uint bits = bins.table.bits();
    const cl_int4 lo{{bins.lo[0], bins.lo[1], bins.lo[2], 0}},
        hi{{bins.hi[0], bins.hi[1], bins.hi[2], 0}};
    const float Rf = float(R), gradScale = float(-6.0 / (R * R * h));

    const std::size_t nc = candidates.size(), V = KdeBlocks::kVoxels, G = 3 * V;
    const std::size_t batch = std::min(nc, kMaxLeavesPerLaunch);
    HostArray<float> density(batch * V), gradient(s.gradient ? batch * G : 0);
    const auto densityBuf =
        hostBuffer(rt, CL_MEM_WRITE_ONLY | CL_MEM_USE_HOST_PTR, density.data(), density.bytes());
    cl::ClBuffer gradientBuf;
    if (s.gradient)
        gradientBuf = hostBuffer(rt, CL_MEM_WRITE_ONLY | CL_MEM_USE_HOST_PTR, gradient.data(),
                                 gradient.bytes());
    setArg<KdeArg::particles>(kernel, particles.get());
    setArg<KdeArg::cellRange>(kernel, cellRange.get());
    setArg<KdeArg::keys>(kernel, keys.get());
    setArg<KdeArg::slots>(kernel, slots.get());
    setArg<KdeArg::bits>(kernel, bits);
    setArg<KdeArg::occupiedLo>(kernel, lo);
    setArg<KdeArg::occupiedHi>(kernel, hi);
    setArg<KdeArg::leaves>(kernel, leaves.get());
    setArg<KdeArg::K>(kernel, cl_int(bins.cellsPerAxis));
    setArg<KdeArg::R>(kernel, Rf);
    setArg<KdeArg::gradScale>(kernel, gradScale);
    setArg<KdeArg::density>(kernel, densityBuf.get());
    setArg<KdeArg::gradient>(kernel, gradientBuf.get());
    clock.lap("buffers");

    out.origins.reserve(nc);
    out.density.reserve(nc * V);
    clbake::adviseHugePages(out.density.data(), nc * V * sizeof(float));
    if (s.gradient) {
        out.gradient.reserve(nc * G);
        clbake::adviseHugePages(out.gradient.data(), nc * G * sizeof(float));
    }
    double tDevice = 0;
    for (std::size_t first = 0; first < nc; first += batch) {
        const cl_uint count = cl_uint(std::min(batch, nc - first));
        setArg<KdeArg::leafBase>(kernel, cl_uint(first));
        setArg<KdeArg::leafCount>(kernel, count);
        const std::size_t global =
            (std::size_t(count) * 8 + kWorkGroup - 1) / kWorkGroup * kWorkGroup;
        cl_event done = nullptr;
        check(clEnqueueNDRangeKernel(rt.queue.get(), kernel, 1, nullptr, &global, &kWorkGroup, 0,
                                     nullptr, &done),
              "clEnqueueNDRangeKernel(kde)");
        cl::ClEvent event(done);
        cl_int status = CL_SUCCESS;
        void* dMap = clEnqueueMapBuffer(rt.queue.get(), densityBuf.get(), CL_TRUE, CL_MAP_READ, 0,
                                        std::size_t(count) * V * 4, 0, nullptr, nullptr, &status);
        check(status, "clEnqueueMapBuffer(density)");
        void* gMap = nullptr;
        if (s.gradient) {
            gMap = clEnqueueMapBuffer(rt.queue.get(), gradientBuf.get(), CL_TRUE, CL_MAP_READ, 0,
                                      std::size_t(count) * G * 4, 0, nullptr, nullptr, &status);
            check(status, "clEnqueueMapBuffer(gradient)");
        }
        clock.lap("kernel");
        if (profile) {
            cl_ulong t0 = 0, t1 = 0;
            clGetEventProfilingInfo(done, CL_PROFILING_COMMAND_START, sizeof t0, &t0, nullptr);
            clGetEventProfilingInfo(done, CL_PROFILING_COMMAND_END, sizeof t1, &t1, nullptr);
            tDevice += double(t1 - t0) * 1e-6;
        }
        const float* d = static_cast<const float*>(dMap);
        const float* g = static_cast<const float*>(gMap);
        for (std::size_t c = 0; c < count; ++c) {
            const float* block = d + c * V;
            std::size_t active = 0;
            float mx = 0;
            for (std::size_t v = 0; v < V; ++v) active += block[v] > 0, mx = std::max(mx, block[v]);
            if (!active) continue;
            const auto& o = candidates[first + c];
            out.origins.push_back({o[0] * 8, o[1] * 8, o[2] * 8});
            out.density.insert(out.density.end(), block, block + V);
            if (g) out.gradient.insert(out.gradient.end(), g + c * G, g + (c + 1) * G);
            out.activeVoxels += active;
            out.maxDensity = std::max(out.maxDensity, double(mx));
        }
        check(clEnqueueUnmapMemObject(rt.queue.get(), densityBuf.get(), dMap, 0, nullptr, nullptr),
              "clEnqueueUnmapMemObject");
        if (gMap)
            check(clEnqueueUnmapMemObject(rt.queue.get(), gradientBuf.get(), gMap, 0, nullptr,
                                          nullptr),
                  "clEnqueueUnmapMemObject");
        clock.lap("readback");
    }
    check(clFinish(rt.queue.get()), "clFinish");
    if (profile)
        std::fprintf(
            stderr,
            "bakeOpenCl: %zu particles, %zu leaves, %zu candidates, %zu kept:%s, device %.1f ms\n",
            xyz.size() / 3 - bins.skipped, bins.leaves.size(), nc, out.origins.size(),
            clock.report.c_str(), tDevice);
    return out;
}

}  // namespace plume::kernels
