// SPDX-License-Identifier: MIT
// Gather of eq. 1 (and eq. 2) into the 8^3 leaves of a sparse grid; the host side and the
// particle layout are in OpenClBins.cpp and KdeOpenCl.cpp.
//
// One work-item computes one 4^3 sub-block of a candidate leaf (8 work-items, one leaf, per
// work-group): its 64 voxels are four x-slices of 16 voxels (lanes = 4 y by 4 z), each a
// float16, so the particle loop is written in vectors and does not rely on PoCL vectorising
// across work-items (it does not, once the kernel has a particle loop: a work-item-per-voxel
// version ran scalar and 25x slower). Per particle the y-z part of the distance is computed
// once for the four slices, whose x offset is a scalar: 65 instructions per particle and 64
// voxels with the gradient, 45 without, all sums in registers.
//
// Candidates: the particles of the columns of cells within reach r of the sub-block (cells
// C = 8 / K voxels wide, K = 8 for small R, where finer cells waste fewer interactions than
// their extra columns cost, else 4), each column's z window one contiguous range (the host
// sorts a column's particles by leaf z, then cell z, across leaves); slices a column cannot
// reach are skipped for all of its particles. Particles are read from global memory in that fixed order: no atomics, no
// local memory (on a CPU device it is the same memory), so the sums do not depend on how work
// is scheduled. Sums run in float for at most FLUSH particles, then go into a float-float pair
// (TwoSum): 10^6 coincident particles stay within 5e-7 of the float64 sum.
//
// Coordinates are in voxel units, relative to the corner of the particle's own leaf (in
// [0, 8]); w carries that leaf's z index.
//
// The host/device contract (leaf keys, the table's hash, the particle and cell-range layouts,
// the voxel order, the kernels' argument list) is kernels/src/ClShared.h, whose text is put
// ahead of this file's when the program is built (KdeOpenCl.cpp): plume_* and PLUME_* below.

#define FLUSH 64
#define NEAR 2
#define NEAR_SIDE (2 * NEAR + 1)

// Floor division for signed ints (>> of a negative value is implementation-defined in C).
inline int floorDiv(int a, int b) { return (a >= 0 ? a : a - b + 1) / b; }

// Slot of an occupied leaf in the host-built hash table (linear probing); -1 when empty.
inline int findLeaf(global const ulong* keys, global const int* slots, uint bits, int3 leaf) {
    const ulong key = plume_pack_leaf(leaf.x, leaf.y, leaf.z);
    const uint mask = (1u << bits) - 1u;
    uint slot = plume_leaf_slot(key, bits);
    for (;;) {
        const ulong k = keys[slot];
        if (k == key) return slots[slot];
        if (k == PLUME_LEAF_KEY_EMPTY) return -1;
        slot = (slot + 1u) & mask;
    }
}

// hi + lo += x without losing the rounding error of the addition (Knuth's TwoSum).
inline void twoSum(float16* hi, float16* lo, float16 x) {
    const float16 s = *hi + x;
    const float16 bb = s - *hi;
    *lo += (*hi - (s - bb)) + (x - bb);
    *hi = s;
}

// The sums live in named variables, one set per x-slice: PoCL's pipeline does not unroll a
// loop over an array of float16 sums, which then stay in memory (a load and a store per FMA).
#define PLUME_SLICES(X) X(0) X(1) X(2) X(3)
#define PLUME_DECLARE(i)                                                                  \
    float16 rho##i = 0.0f, gx##i = 0.0f, gy##i = 0.0f, gz##i = 0.0f;                      \
    float16 rhoHi##i = 0.0f, gxHi##i = 0.0f, gyHi##i = 0.0f, gzHi##i = 0.0f;              \
    float16 rhoLo##i = 0.0f, gxLo##i = 0.0f, gyLo##i = 0.0f, gzLo##i = 0.0f;
#define PLUME_ACCUMULATE(i)                                                               \
    if (every || (slices & (1 << i))) {                                                     \
        const float dx = (float)(i)-px;                                                   \
        const float16 q = fmax(t - dx * dx * invR2, 0.0f);                                \
        const float16 q2 = q * q;                                                         \
        rho##i = fma(q2, q, rho##i);                                                      \
        if (grad) {                                                                       \
            gx##i = fma(q2, (float16)dx, gx##i);                                          \
            gy##i = fma(q2, dy, gy##i);                                                   \
            gz##i = fma(q2, dz, gz##i);                                                   \
        }                                                                                 \
    }
#define PLUME_FLUSH(i)                                                                    \
    twoSum(&rhoHi##i, &rhoLo##i, rho##i);                                                 \
    rho##i = 0.0f;                                                                        \
    if (grad) {                                                                           \
        twoSum(&gxHi##i, &gxLo##i, gx##i);                                                \
        twoSum(&gyHi##i, &gyLo##i, gy##i);                                                \
        twoSum(&gzHi##i, &gzLo##i, gz##i);                                                \
        gx##i = gy##i = gz##i = 0.0f;                                                     \
    }
#define PLUME_STORE(i)                                                                    \
    storeSlice(rhoHi##i + rhoLo##i, leafOut, sx + i, sy, sz);                             \
    if (grad)                                                                             \
        storeGradientSlice((gxHi##i + gxLo##i) * gradScale, (gyHi##i + gyLo##i) * gradScale, \
                           (gzHi##i + gzLo##i) * gradScale, leafGrad, sx + i, sy, sz);

// Writes one x-slice (lanes = 4 y by 4 z) into the leaf's voxel order (plume_leaf_voxel).
inline void storeSlice(float16 v, global float* leafOut, int x, int sy, int sz) {
    global float* row = leafOut + plume_leaf_voxel(x, sy, sz);
    vstore4(v.s0123, 0, row);
    vstore4(v.s4567, 0, row + 8);
    vstore4(v.s89ab, 0, row + 16);
    vstore4(v.scdef, 0, row + 24);
}

inline void storeGradientSlice(float16 gx, float16 gy, float16 gz, global float* leafGrad, int x,
                               int sy, int sz) {
    float ax[16], ay[16], az[16];
    vstore16(gx, 0, ax);
    vstore16(gy, 0, ay);
    vstore16(gz, 0, az);
    for (int l = 0; l < 16; ++l) {
        const int v = plume_leaf_voxel(x, sy + (l >> 2), sz + (l & 3));
        vstore3((float3)(ax[l], ay[l], az[l]), v, leafGrad);
    }
}

inline void gather(global const float4* particles, global const uint* cellRange,
                   global const ulong* keys, global const int* slots, uint bits, int3 occupiedLo,
                   int3 occupiedHi, global const int4* leaves, uint leafBase, uint leafCount, int K, float R,
                   float gradScale, global float* density, global float* gradient,
                   const bool grad) {
    const uint gid = get_global_id(0);
    const uint leaf = gid >> 3;
    if (leaf >= leafCount) return;
    const int3 L = leaves[leafBase + leaf].xyz;
    // Sub-block corner within the leaf, in voxels.
    const int sx = (int)((gid >> 2) & 1u) * 4, sy = (int)((gid >> 1) & 1u) * 4,
              sz = (int)(gid & 1u) * 4;
    const float R2 = R * R, invR2 = 1.0f / R2;
    const float16 laneY = (float16)(0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3);
    const float16 laneZ = (float16)(0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3);

    // Cells (2 voxels wide, 4 per leaf axis, numbered from this leaf's corner) that can hold a
    // particle closer than R to a voxel centre of the sub-block, whose centres span [s, s + 3].
    const int C = 8 / K;  // cell width in voxels
    const float invC = (float)K * 0.125f;
    const int cx0 = (int)floor((sx - R) * invC), cx1 = (int)floor((sx + 3 + R) * invC);
    const int cy0 = (int)floor((sy - R) * invC), cy1 = (int)floor((sy + 3 + R) * invC);
    const int czMin = (int)floor((sz - R) * invC), czMax = (int)floor((sz + 3 + R) * invC);

    // The neighbouring leaves this sub-block can reach, looked up once (NEAR leaves each way).
    int3 nLo = (int3)(floorDiv(cx0, K), floorDiv(cy0, K), floorDiv(czMin, K));
    int3 nHi = (int3)(floorDiv(cx1, K), floorDiv(cy1, K), floorDiv(czMax, K));
    nLo = max(nLo, occupiedLo - L);
    nHi = min(nHi, occupiedHi - L);
    const bool useTable = all(nLo >= -NEAR) && all(nHi <= NEAR);
    int near[NEAR_SIDE * NEAR_SIDE * NEAR_SIDE];
    if (useTable)
        for (int x = nLo.x; x <= nHi.x; ++x)
            for (int y = nLo.y; y <= nHi.y; ++y)
                for (int z = nLo.z; z <= nHi.z; ++z)
                    near[((x + NEAR) * NEAR_SIDE + y + NEAR) * NEAR_SIDE + z + NEAR] =
                        findLeaf(keys, slots, bits, L + (int3)(x, y, z));

    PLUME_SLICES(PLUME_DECLARE)
    int pending = 0;
    const float Lz = (float)L.z;

    for (int cx = cx0; cx <= cx1; ++cx) {
        const float gapX = fmax(0.0f, fmax((float)(C * cx - (sx + 3)), (float)(sx - (C * cx + C))));
        const int lx = floorDiv(cx, K);
        if (lx < nLo.x || lx > nHi.x) continue;
        for (int cy = cy0; cy <= cy1; ++cy) {
            const float gapY =
                fmax(0.0f, fmax((float)(C * cy - (sy + 3)), (float)(sy - (C * cy + C))));
            const float rest = R2 - gapX * gapX - gapY * gapY;
            if (rest <= 0.0f) continue;
            const int ly = floorDiv(cy, K);
            if (ly < nLo.y || ly > nHi.y) continue;
            const float w = sqrt(rest);
            const int cz0 = (int)floor((sz - w) * invC), cz1 = (int)floor((sz + 3 + w) * invC);
            const int column = (cx - K * lx) * K + (cy - K * ly);
            // The x-slices this column of cells can reach at all (the same for every particle
            // in it, so the test in the loop is predictable); a skipped slice would add 0.
            int slices = 0;
            for (int i = 0; i < 4; ++i) {
                const float g = fmax(0.0f, fmax((float)(C * cx - (sx + i)), (float)(sx + i - (C * cx + C))));
                slices |= (g * g + gapY * gapY < R2) << i;
            }
            // The column's particles are contiguous across leaves (ordered by leaf z, then
            // cell z): one range from the first leaf in the window to the last.
            int first = -1, last = -1, zFirst = 0, zLast = 0;
            for (int lz = max(floorDiv(cz0, K), nLo.z); lz <= min(floorDiv(cz1, K), nHi.z); ++lz) {
                const int cell =
                    useTable ? near[((lx + NEAR) * NEAR_SIDE + ly + NEAR) * NEAR_SIDE + lz + NEAR]
                             : findLeaf(keys, slots, bits, L + (int3)(lx, ly, lz));
                if (cell < 0) continue;
                if (first < 0) first = cell, zFirst = max(cz0 - K * lz, 0);
                last = cell, zLast = min(cz1 - K * lz, K - 1);
            }
            if (first < 0) continue;
            const uint firstRange = plume_cell_range_start((uint)first, (uint)column, (uint)K);
            const uint lastRange = plume_cell_range_start((uint)last, (uint)column, (uint)K);
            uint p = cellRange[firstRange + (uint)zFirst];
            const uint end = cellRange[lastRange + (uint)zLast + 1u];
            // Particle position relative to the sub-block's corner; w holds the particle's leaf z.
            const float ox = (float)(8 * lx - sx), oy = (float)(8 * ly - sy);
            while (p < end) {
                const uint n = min(end - p, (uint)(FLUSH - pending));
                const uint stop = p + n;
                // Two copies of the loop: all four slices (most columns), or some of them.
#define PLUME_PARTICLES                                                                        \
    for (; p < stop; ++p) {                                                                    \
        const float4 q4 = particles[p];                                                        \
        const float px = q4.x + ox, py = q4.y + oy;                                            \
        const float pz = q4.z + fma(8.0f, q4.w - Lz, (float)(-sz));                            \
        const float16 dy = laneY - py, dz = laneZ - pz;                                        \
        const float16 t = fma(-(fma(dz, dz, dy * dy)), (float16)invR2, (float16)1.0f);         \
        PLUME_SLICES(PLUME_ACCUMULATE)                                                         \
    }
                if (slices == 15) {
                    const bool every = true;
                    PLUME_PARTICLES
                } else {
                    const bool every = false;
                    PLUME_PARTICLES
                }
                pending += (int)n;
                if (pending == FLUSH) {
                    PLUME_SLICES(PLUME_FLUSH)
                    pending = 0;
                }
            }
        }
    }
    if (pending) {
        PLUME_SLICES(PLUME_FLUSH)
    }
    global float* leafOut = density + (size_t)leaf * 512;
    global float* leafGrad = grad ? gradient + (size_t)leaf * 1536 : gradient;
    PLUME_SLICES(PLUME_STORE)
}

// Global size: 8 work-items per candidate leaf (rounded up to the work-group size). The
// parameters are ClShared.h's PLUME_KDE_ARGUMENTS, in its order; the host sets them by name.
#define PLUME_CL_BUFFER(name, type) global type* name
#define PLUME_CL_VALUE(name, type) type name

kernel void kdeDensity(
    PLUME_KDE_ARGUMENTS(PLUME_CL_BUFFER, PLUME_CL_VALUE, PLUME_SHARED_COMMA)) {
    gather(particles, cellRange, keys, slots, bits, occupiedLo.xyz, occupiedHi.xyz, leaves,
           leafBase, leafCount, K, R, gradScale, density, gradient, false);
}

kernel void kdeDensityGradient(
    PLUME_KDE_ARGUMENTS(PLUME_CL_BUFFER, PLUME_CL_VALUE, PLUME_SHARED_COMMA)) {
    gather(particles, cellRange, keys, slots, bits, occupiedLo.xyz, occupiedHi.xyz, leaves,
           leafBase, leafCount, K, R, gradScale, density, gradient, true);
}
