// SPDX-License-Identifier: MIT
// Private to kernels/: the contract between the host and the OpenCL bake, in one file compiled
// by C++ (OpenClBins.h, KdeOpenCl.cpp, KdeBins.cpp, Occlusion.cpp) and by OpenCL C (its text is
// put ahead of kernels/kde.cl's when the program is built: KdeOpenCl.cpp). Leaf-key packing,
// the leaf table's hash, the particle record, the cell-range index, the voxel order and the
// kernels' argument list, each written once; checked at compile time on both sides, as
// nanovdb's PNanoVDB.h checks the structs it shares between C++ and its GPU languages.
// Plain C that both languages accept: macros for constants, functions with plume_ names, casts
// through PLUME_AS (C++ builds with -Wold-style-cast).
#ifndef PLUME_KERNELS_CL_SHARED_H
#define PLUME_KERNELS_CL_SHARED_H

#if defined(__OPENCL_C_VERSION__)
typedef ulong plume_u64;
typedef long plume_i64;
typedef uint plume_u32;
typedef int plume_i32;
#define PLUME_AS(T, v) ((T)(v))
#define PLUME_U64(v) v##UL
#define PLUME_SHARED_FN inline
// OpenCL C 1.2 has no static_assert: an array of negative size stops the build instead.
#define PLUME_SHARED_ASSERT(cond, name) typedef char plume_assert_##name[(cond) ? 1 : -1]
#else
#include <cstdint>
namespace plume::kernels::shared {
using plume_u64 = std::uint64_t;
using plume_i64 = std::int64_t;
using plume_u32 = std::uint32_t;
using plume_i32 = std::int32_t;
#define PLUME_AS(T, v) static_cast<T>(v)
#define PLUME_U64(v) v##ULL
#define PLUME_SHARED_FN constexpr
#define PLUME_SHARED_ASSERT(cond, name) static_assert(cond, #name)
#endif

// ---- Leaf keys: leaf coordinates (voxel index / 8), each in [-2^20, 2^20), biased and packed
// in 21 bits each, x highest: packed keys sort like (x, y, z), and the top bit is never set.
#define PLUME_LEAF_KEY_BITS 21
#define PLUME_LEAF_KEY_BIAS (1 << 20)
#define PLUME_LEAF_KEY_MASK ((PLUME_U64(1) << PLUME_LEAF_KEY_BITS) - PLUME_U64(1))
/// An empty slot of the leaf table (no packed key equals it: its top bit is set).
#define PLUME_LEAF_KEY_EMPTY (~PLUME_U64(0))
/// Fibonacci hashing: the top `bits` bits of key * 2^64 / phi.
#define PLUME_LEAF_HASH_MULTIPLIER PLUME_U64(0x9E3779B97F4A7C15)

PLUME_SHARED_ASSERT(PLUME_LEAF_KEY_BIAS == 1 << (PLUME_LEAF_KEY_BITS - 1), bias_is_half_the_range);
PLUME_SHARED_ASSERT(3 * PLUME_LEAF_KEY_BITS < 64, keys_leave_the_top_bit_clear);

/// Whether a leaf can be keyed: every coordinate in [-2^20, 2^20).
PLUME_SHARED_FN bool plume_leaf_in_range(plume_i64 x, plume_i64 y, plume_i64 z) {
    return x >= -PLUME_LEAF_KEY_BIAS && x < PLUME_LEAF_KEY_BIAS && y >= -PLUME_LEAF_KEY_BIAS &&
           y < PLUME_LEAF_KEY_BIAS && z >= -PLUME_LEAF_KEY_BIAS && z < PLUME_LEAF_KEY_BIAS;
}

/// The key of leaf (x, y, z); only for plume_leaf_in_range(x, y, z).
PLUME_SHARED_FN plume_u64 plume_pack_leaf(plume_i64 x, plume_i64 y, plume_i64 z) {
    return (PLUME_AS(plume_u64, x + PLUME_LEAF_KEY_BIAS) << (2 * PLUME_LEAF_KEY_BITS)) |
           (PLUME_AS(plume_u64, y + PLUME_LEAF_KEY_BIAS) << PLUME_LEAF_KEY_BITS) |
           PLUME_AS(plume_u64, z + PLUME_LEAF_KEY_BIAS);
}

/// One coordinate (axis 0 = x, 1 = y, 2 = z) of a packed key.
PLUME_SHARED_FN plume_i32 plume_unpack_leaf(plume_u64 key, int axis) {
    return PLUME_AS(plume_i32, PLUME_AS(plume_i64, (key >> ((2 - axis) * PLUME_LEAF_KEY_BITS)) &
                                                       PLUME_LEAF_KEY_MASK) -
                                   PLUME_LEAF_KEY_BIAS);
}

/// Home slot of a key in a table of 2^bits slots (1 <= bits <= 32), probed linearly from there.
PLUME_SHARED_FN plume_u32 plume_leaf_slot(plume_u64 key, plume_u32 bits) {
    return PLUME_AS(plume_u32, (key * PLUME_LEAF_HASH_MULTIPLIER) >> (64u - bits));
}

// ---- The binned particles (OpenClBins.h): per particle PLUME_KDE_PARTICLE_FLOATS floats, the
// leaf-local x, y, z in voxels and the leaf's z index (a float4 on the device). Per leaf, per
// column of cells (K x K columns), K + 1 offsets into the particles: where each of the column's
// K cells starts in this leaf, and where the last ends.
#define PLUME_KDE_PARTICLE_FLOATS 4

/// Index in cellRange of the first of the K + 1 offsets of (leaf, column).
PLUME_SHARED_FN plume_u32 plume_cell_range_start(plume_u32 leaf, plume_u32 column, plume_u32 K) {
    return (leaf * K * K + column) * (K + 1u);
}

// ---- A leaf's voxels: 8^3, x slowest (the order of KdeBlocks and of the kernels' output).
#define PLUME_LEAF_DIM 8
PLUME_SHARED_FN int plume_leaf_voxel(int x, int y, int z) {
    return (x * PLUME_LEAF_DIM + y) * PLUME_LEAF_DIM + z;
}

// ---- The arguments of kdeDensity and kdeDensityGradient, in order. kde.cl declares its
// parameters from this list and the host sets them by these names (KdeOpenCl.cpp), so the two
// cannot drift apart. BUFFER(name, element type): a global pointer (host: a cl_mem);
// VALUE(name, type): a value (host: the cl_ type of that name). SEP goes between entries.
// clang-format off
#define PLUME_KDE_ARGUMENTS(BUFFER, VALUE, SEP)                                                   \
    BUFFER(particles, const float4) SEP /* the binned particles, PLUME_KDE_PARTICLE_FLOATS each */ \
    BUFFER(cellRange, const uint) SEP   /* offsets into particles, plume_cell_range_start */      \
    BUFFER(keys, const ulong) SEP       /* the leaf table: keys (PLUME_LEAF_KEY_EMPTY if none) */  \
    BUFFER(slots, const int) SEP        /* the leaf table: leaf index of each key */              \
    VALUE(bits, uint) SEP               /* the table has 2^bits slots */                          \
    VALUE(occupiedLo, int4) SEP         /* bounding box of the occupied leaves (xyz) */            \
    VALUE(occupiedHi, int4) SEP                                                                   \
    BUFFER(leaves, const int4) SEP      /* the candidate leaves (xyz) */                          \
    VALUE(leafBase, uint) SEP           /* this launch's first candidate */                       \
    VALUE(leafCount, uint) SEP          /* and how many */                                        \
    VALUE(K, int) SEP                   /* cells per leaf axis (4 or 8) */                        \
    VALUE(R, float) SEP                 /* kernel radius in voxels */                             \
    VALUE(gradScale, float) SEP         /* -6 / (R^2 h): eq. 2's factor */                        \
    BUFFER(density, float) SEP          /* out: 512 floats per launched leaf */                   \
    BUFFER(gradient, float)             /* out: 3 x 512 floats per launched leaf (if asked) */
// clang-format on
#define PLUME_KDE_ARGUMENT_COUNT 15
#define PLUME_SHARED_COMMA ,
#define PLUME_SHARED_PLUS +
#define PLUME_SHARED_ONE(name, type) 1
PLUME_SHARED_ASSERT(PLUME_KDE_ARGUMENTS(PLUME_SHARED_ONE, PLUME_SHARED_ONE, PLUME_SHARED_PLUS) ==
                        PLUME_KDE_ARGUMENT_COUNT,
                    argument_count);

#if defined(__OPENCL_C_VERSION__)
PLUME_SHARED_ASSERT(sizeof(float4) == PLUME_KDE_PARTICLE_FLOATS * sizeof(float), particle_record);
PLUME_SHARED_ASSERT(sizeof(ulong) == 8 && sizeof(int4) == 16, key_and_leaf_sizes);
#else
// The same rules evaluated by the C++ compiler.
PLUME_SHARED_ASSERT(plume_pack_leaf(-PLUME_LEAF_KEY_BIAS, -PLUME_LEAF_KEY_BIAS,
                                    -PLUME_LEAF_KEY_BIAS) == 0,
                    lowest_leaf_is_key_0);
PLUME_SHARED_ASSERT(plume_pack_leaf(PLUME_LEAF_KEY_BIAS - 1, PLUME_LEAF_KEY_BIAS - 1,
                                    PLUME_LEAF_KEY_BIAS - 1) == (PLUME_U64(1) << 63) - 1,
                    highest_leaf_fills_63_bits);
PLUME_SHARED_ASSERT(plume_pack_leaf(-1, PLUME_LEAF_KEY_BIAS - 1, PLUME_LEAF_KEY_BIAS - 1) <
                            plume_pack_leaf(0, -PLUME_LEAF_KEY_BIAS, -PLUME_LEAF_KEY_BIAS) &&
                        plume_pack_leaf(3, -1, PLUME_LEAF_KEY_BIAS - 1) <
                            plume_pack_leaf(3, 0, -PLUME_LEAF_KEY_BIAS),
                    keys_sort_like_xyz);
inline constexpr plume_u64 kProbeKey =
    plume_pack_leaf(-PLUME_LEAF_KEY_BIAS, 7, PLUME_LEAF_KEY_BIAS - 1);
PLUME_SHARED_ASSERT(plume_unpack_leaf(kProbeKey, 0) == -PLUME_LEAF_KEY_BIAS &&
                        plume_unpack_leaf(kProbeKey, 1) == 7 &&
                        plume_unpack_leaf(kProbeKey, 2) == PLUME_LEAF_KEY_BIAS - 1,
                    unpack_inverts_pack);
PLUME_SHARED_ASSERT(plume_leaf_slot(PLUME_LEAF_KEY_EMPTY - 1, 10) < (1u << 10) &&
                        plume_leaf_slot(12345, 32) != 0,
                    slot_in_table);
PLUME_SHARED_ASSERT(plume_cell_range_start(1, 0, 4) == 4 * 4 * 5 &&
                        plume_leaf_voxel(7, 7, 7) == 511,
                    layouts);

/// The kernels' arguments by name: KdeArg::particles is index 0, and so on.
#define PLUME_SHARED_NAME(name, type) name
#define PLUME_SHARED_STRING(name, type) #name
#define PLUME_SHARED_TRUE(name, type) true
#define PLUME_SHARED_FALSE(name, type) false
enum class KdeArg : unsigned {
    PLUME_KDE_ARGUMENTS(PLUME_SHARED_NAME, PLUME_SHARED_NAME, PLUME_SHARED_COMMA)
};
inline constexpr const char* kKdeArgumentNames[] = {
    PLUME_KDE_ARGUMENTS(PLUME_SHARED_STRING, PLUME_SHARED_STRING, PLUME_SHARED_COMMA)};
inline constexpr bool kKdeArgumentIsBuffer[] = {
    PLUME_KDE_ARGUMENTS(PLUME_SHARED_TRUE, PLUME_SHARED_FALSE, PLUME_SHARED_COMMA)};
static_assert(sizeof kKdeArgumentNames / sizeof kKdeArgumentNames[0] == PLUME_KDE_ARGUMENT_COUNT &&
              static_cast<unsigned>(KdeArg::gradient) + 1 == PLUME_KDE_ARGUMENT_COUNT);
}  // namespace plume::kernels::shared
#endif

#endif  // PLUME_KERNELS_CL_SHARED_H
