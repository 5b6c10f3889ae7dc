// SPDX-License-Identifier: MIT
// The read path's two-core pipeline (ChunkPipeline.h): converts run in chunk order, each after
// its read and before its slot is reused; an exception from either side comes back to the
// caller with no chunk read after a failed convert; and whole steps of several chunks (H5Part,
// PIConGPU-style openPMD, PartType; NaN rows in a later chunk, ids reversed) read the same with
// the helper as inline (PLUME_READ_HELPER=0), bit for bit.
#include <gtest/gtest.h>

#include <stdlib.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "ChunkPipeline.h"
#include "TestFiles.h"
#include "plume/ingest/Dataset.h"

using namespace plume::ingest;
using plume::test::H5Builder;
using plume::test::TempDir;

namespace {

// Sets PLUME_READ_HELPER for one scope.
struct HelperSwitch {
    explicit HelperSwitch(bool on) { ::setenv("PLUME_READ_HELPER", on ? "1" : "0", 1); }
    ~HelperSwitch() { ::unsetenv("PLUME_READ_HELPER"); }
};

}  // namespace

TEST(ChunkPipeline, ConvertsInOrderAfterEachReadWithoutReusingABusySlot) {
    for (bool helper : {true, false}) {
        HelperSwitch sw(helper);
        constexpr std::size_t kCount = 200;
        std::vector<int> slotChunk(2, -1);  // which chunk each slot holds
        std::vector<std::size_t> order;
        std::atomic<int> bad{0};
        pipeline::run(
            kCount,
            [&](std::size_t k, int slot) {
                if (slot != int(k % 2)) ++bad;
                slotChunk[std::size_t(slot)] = int(k);
            },
            [&](std::size_t k, int slot) {
                if (slotChunk[std::size_t(slot)] != int(k)) ++bad;  // overwritten too early
                order.push_back(k);
            });
        EXPECT_EQ(bad.load(), 0) << "helper " << helper;
        ASSERT_EQ(order.size(), kCount);
        for (std::size_t k = 0; k < kCount; ++k) EXPECT_EQ(order[k], k);
    }
}

TEST(ChunkPipeline, ErrorsOfEitherSideReachTheCaller) {
    for (bool helper : {true, false}) {
        HelperSwitch sw(helper);
        std::size_t reads = 0, converts = 0;
        EXPECT_THROW(pipeline::run(
                         50, [&](std::size_t, int) { ++reads; },
                         [&](std::size_t k, int) {
                             ++converts;
                             if (k == 3) throw std::runtime_error("convert failed");
                         }),
                     std::runtime_error);
        EXPECT_LE(reads, 6u) << "chunks read after the failed convert";  // at most two ahead
        EXPECT_EQ(converts, 4u);
        reads = converts = 0;
        EXPECT_THROW(pipeline::run(
                         50,
                         [&](std::size_t k, int) {
                             if (k == 7) throw std::runtime_error("read failed");
                             ++reads;
                         },
                         [&](std::size_t, int) { ++converts; }),
                     std::runtime_error);
        EXPECT_EQ(reads, 7u);
        EXPECT_EQ(converts, 7u);  // every chunk read was converted before run() returned
    }
}

namespace {

constexpr std::size_t kRows = 3 * 65536 + 4321;  // four chunks, the last partial

// Positions with NaN rows in the third chunk (the bad-chunk path, on the helper), reversed ids.
void cloud(std::vector<float>& x, std::vector<float>& y, std::vector<float>& z,
           std::vector<double>& ids) {
    x.resize(kRows), y.resize(kRows), z.resize(kRows), ids.resize(kRows);
    std::uint64_t s = 12345;
    for (std::size_t i = 0; i < kRows; ++i) {
        float* v[3] = {&x[i], &y[i], &z[i]};
        for (float* p : v) {
            s ^= s << 13, s ^= s >> 7, s ^= s << 17;
            *p = 100.0f + float(s >> 40) / float(1 << 20);
        }
        ids[i] = double(kRows - i);
    }
    x[2 * 65536 + 17] = std::numeric_limits<float>::quiet_NaN();
    z[2 * 65536 + 999] = std::numeric_limits<float>::infinity();
}

ParticleStep readWith(const std::string& path, bool helper) {
    HelperSwitch sw(helper);
    return Dataset::open(path).readStep(0, {.ids = true, .allAttributes = true});
}

void expectSame(const std::string& path) {
    const ParticleStep a = readWith(path, true), b = readWith(path, false);
    EXPECT_EQ(a.count(), kRows - 2) << path;
    EXPECT_EQ(a.droppedNonFinite, 2u) << path;
    EXPECT_EQ(a.origin, b.origin) << path;
    EXPECT_EQ(a.offsets, b.offsets) << path;
    EXPECT_EQ(a.ids, b.ids) << path;
    EXPECT_EQ(a.duplicateIds, b.duplicateIds) << path;
    EXPECT_EQ(a.bounds.lo, b.bounds.lo) << path;
    EXPECT_EQ(a.bounds.hi, b.bounds.hi) << path;
    EXPECT_EQ(a.dropped.ids, b.dropped.ids) << path;
    ASSERT_EQ(a.attributes.size(), b.attributes.size()) << path;
    for (std::size_t k = 0; k < a.attributes.size(); ++k)
        EXPECT_EQ(a.attributes[k].values, b.attributes[k].values) << path;
}

std::vector<double> widen(const std::vector<float>& v) {
    return std::vector<double>(v.begin(), v.end());
}

}  // namespace

TEST(ChunkPipeline, StepsOfSeveralChunksReadTheSameWithTheHelperAsInline) {
    if (!pipeline::helperEnabled()) GTEST_SKIP() << "one core: no helper";
    TempDir dir;
    std::vector<float> x, y, z;
    std::vector<double> ids;
    cloud(x, y, z, ids);
    {  // H5Part: float32 x, y, z
        const std::string path = dir.file("s.h5part");
        H5Builder b(path);
        b.group("/Step#0").floats("/Step#0/x", x).floats("/Step#0/y", y).floats("/Step#0/z", z);
        b.numbers("/Step#0/id", ids, {}, H5T_STD_U64LE).floats("/Step#0/mass", y);
        b.close();
        expectSame(path);
    }
    {  // openPMD as PIConGPU writes it: float32 in-cell position, int32 cell, unitSI
        const std::string path = dir.file("o.h5");
        H5Builder b(path);
        b.stringAttribute("/", "openPMD", "1.1.0").stringAttribute("/", "basePath", "/data/%T/");
        b.stringAttribute("/", "iterationEncoding", "groupBased");
        b.stringAttribute("/", "iterationFormat", "/data/%T/");
        b.stringAttribute("/", "particlesPath", "particles/");
        const std::string sp = "/data/0/particles/e/";
        const std::vector<float>* pos[3] = {&x, &y, &z};
        std::vector<double> cells(kRows);
        for (std::size_t i = 0; i < kRows; ++i) cells[i] = double(i % 777);
        const char* axes[3] = {"x", "y", "z"};
        for (int a = 0; a < 3; ++a) {
            b.numbers(sp + "position/" + axes[a], widen(*pos[a]), {}, H5T_IEEE_F32LE);
            b.attribute(sp + "position/" + axes[a], "unitSI", 1e-6);
            b.numbers(sp + "positionOffset/" + axes[a], cells, {}, H5T_STD_I32LE);
            b.attribute(sp + "positionOffset/" + axes[a], "unitSI", 2.5e-6);
        }
        b.numbers(sp + "id", ids, {}, H5T_STD_U64LE);
        b.attribute("/data/0", "time", 0.0).attribute("/data/0", "timeUnitSI", 1.0);
        b.close();
        expectSame(path);
    }
    {  // PartType: float32 (N, 3) rows
        const std::string path = dir.file("p.h5");
        std::vector<float> rows(3 * kRows);
        for (std::size_t i = 0; i < kRows; ++i)
            rows[3 * i] = x[i], rows[3 * i + 1] = y[i], rows[3 * i + 2] = z[i];
        H5Builder b(path);
        b.group("/Header").attribute("/Header", "Time", 1.0);
        b.floats("/PartType1/Coordinates", rows, {kRows, 3});
        b.numbers("/PartType1/ParticleIDs", ids, {}, H5T_STD_U64LE);
        b.close();
        expectSame(path);
    }
}
