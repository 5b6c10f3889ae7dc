// SPDX-License-Identifier: MIT
#include "plume/cache/VdbGrids.h"

#include <cmath>
#include <cstring>
#include <mutex>

#include "plume/Check.h"
#include "plume/Error.h"
#include "plume/Hash.h"

namespace plume::cache {

using kernels::BakeMetadata;
using kernels::GridFrame;
using kernels::KdeBlocks;

namespace {

void fnv(std::uint64_t& h, const void* data, std::size_t n) {
    h = fnv1a(data, n, h);
}

// OpenVDB refuses a linear transform whose scale cubed is below 3e-15 ("Non-zero scale values
// required": voxels under 1.44e-5, micrometre voxels of SI data). Such a grid is written in
// world units times 2^k, which is exact, with k in plume_world_scale_log2; frameOf divides it
// out. Larger voxels keep world units (and no such key), so their files are as before.
int worldScaleLog2(double voxelSize) {
    if (voxelSize >= 1e-4) return 0;
    int e = 0;
    std::frexp(voxelSize, &e);
    return 1 - e;  // voxelSize * 2^k in [1, 2)
}

openvdb::math::Transform::Ptr transformOf(const GridFrame& frame) {
    if (!(frame.voxelSize > 0) || !std::isfinite(frame.voxelSize))
        throw plume::Error("grid frame: voxel size must be positive and finite");
    const int k = worldScaleLog2(frame.voxelSize);
    auto t = openvdb::math::Transform::createLinearTransform(std::ldexp(frame.voxelSize, k));
    t->postTranslate(openvdb::Vec3d(std::ldexp(frame.origin[0], k), std::ldexp(frame.origin[1], k),
                                    std::ldexp(frame.origin[2], k)));
    return t;
}

void attachScale(openvdb::GridBase& grid, const GridFrame& frame) {
    if (const int k = worldScaleLog2(frame.voxelSize))
        grid.insertMeta("plume_world_scale_log2", openvdb::Int64Metadata(k));
}

void attach(openvdb::GridBase& grid, const BakeMetadata& m) {
    grid.insertMeta("plume_step", openvdb::Int64Metadata(m.step));
    grid.insertMeta("plume_time", openvdb::DoubleMetadata(m.time));
    grid.insertMeta("plume_radius", openvdb::DoubleMetadata(m.radius));
    grid.insertMeta("plume_k", openvdb::DoubleMetadata(m.k));
    grid.insertMeta("plume_voxel_size", openvdb::DoubleMetadata(m.voxelSize));
    grid.insertMeta("plume_max_density", openvdb::DoubleMetadata(m.maxDensity));
    grid.insertMeta("plume_particles", openvdb::Int64Metadata(std::int64_t(m.particles)));
    grid.insertMeta("plume_version", openvdb::StringMetadata(m.version));
    grid.insertMeta("plume_source", openvdb::StringMetadata(m.source));
}

// The first format's checksum (entries written before plume_checksum2): byte-wise FNV-1a over
// active voxels. Only checked, never written.
template <class GridT>
std::uint64_t checksumV1(const GridT& grid) {
    std::uint64_t h = kFnvOffset;
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
        const openvdb::Coord o = leaf->origin();
        fnv(h, &o, sizeof o);
        for (auto it = leaf->cbeginValueOn(); it; ++it) {
            const auto pos = it.pos();
            const auto value = *it;
            fnv(h, &pos, sizeof pos);
            fnv(h, &value, sizeof value);
        }
    }
    return h;
}

template <class GridT>
std::uint64_t checksumOf(const GridT& grid) {
    using Leaf = typename GridT::TreeType::LeafNodeType;
    static_assert(sizeof(typename Leaf::ValueType) * Leaf::SIZE % 8 == 0);
    WordHash h;
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
        const openvdb::Coord o = leaf->origin();
        h.add((std::uint64_t(std::uint32_t(o.x())) << 32) | std::uint32_t(o.y()));
        h.add(std::uint64_t(std::uint32_t(o.z())));
        const auto& mask = leaf->getValueMask();
        for (openvdb::Index w = 0; w < Leaf::NodeMaskType::WORD_COUNT; ++w)
            h.add(mask.template getWord<std::uint64_t>(w));
        std::uint64_t words[sizeof(typename Leaf::ValueType) * Leaf::SIZE / 8];
        std::memcpy(words, leaf->buffer().data(), sizeof words);
        h.add(words, sizeof words / 8);
    }
    return h.value();
}

template <class GridT>
void verify(const GridT& grid) {
    if (const auto v2 = grid.template getMetadata<openvdb::StringMetadata>("plume_checksum2")) {
        if (v2->value() == hex16(checksumOf(grid))) return;
    } else if (const auto v1 =
                   grid.template getMetadata<openvdb::StringMetadata>("plume_checksum")) {
        if (v1->value() == hex16(checksumV1(grid))) return;
    }
    throw plume::Error("checksum mismatch (the file is damaged)");
}

template <class T>
T required(const openvdb::GridBase& grid, const char* name) {
    const auto meta = grid.getMetadata<openvdb::TypedMetadata<T>>(name);
    if (!meta) throw plume::Error("grid '" + grid.getName() + "' has no metadata " + name);
    return meta->value();
}

}  // namespace

void initializeOpenVdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

openvdb::FloatGrid::Ptr toDensityGrid(const KdeBlocks& blocks, const GridFrame& frame,
                                      const BakeMetadata& meta) {
    PLUME_CHECK_EQ(blocks.density.size(), blocks.blockCount() * KdeBlocks::kVoxels);
    initializeOpenVdb();
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setTransform(transformOf(frame));
    attachScale(*grid, frame);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    auto& tree = grid->tree();
    for (std::size_t b = 0; b < blocks.blockCount(); ++b) {
        const auto& o = blocks.origins[b];
        const float* rho = blocks.density.data() + b * KdeBlocks::kVoxels;
        auto* leaf = tree.touchLeaf(openvdb::Coord(o[0], o[1], o[2]));
        for (openvdb::Index v = 0; v < openvdb::Index(KdeBlocks::kVoxels); ++v)
            if (rho[v] > 0) leaf->setValueOn(v, rho[v]);
    }
    tree.prune();  // a block with no positive voxel leaves no leaf behind
    attach(*grid, meta);
    grid->insertMeta("plume_checksum2", openvdb::StringMetadata(hex16(checksumOf(*grid))));
    return grid;
}

openvdb::Vec3SGrid::Ptr toGradientGrid(const KdeBlocks& blocks, const GridFrame& frame,
                                       const BakeMetadata& meta) {
    if (blocks.gradient.size() != 3 * blocks.density.size())
        throw plume::Error("toGradientGrid: the bake holds no gradient");
    initializeOpenVdb();
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setTransform(transformOf(frame));
    attachScale(*grid, frame);
    grid->setName("gradient");
    grid->setVectorType(openvdb::VEC_COVARIANT);  // a gradient: d rho / dx in world units
    auto& tree = grid->tree();
    for (std::size_t b = 0; b < blocks.blockCount(); ++b) {
        const auto& o = blocks.origins[b];
        const float* rho = blocks.density.data() + b * KdeBlocks::kVoxels;
        const float* g = blocks.gradient.data() + 3 * b * KdeBlocks::kVoxels;
        auto* leaf = tree.touchLeaf(openvdb::Coord(o[0], o[1], o[2]));
        for (openvdb::Index v = 0; v < openvdb::Index(KdeBlocks::kVoxels); ++v)
            if (rho[v] > 0)
                leaf->setValueOn(v, openvdb::Vec3s(g[3 * v], g[3 * v + 1], g[3 * v + 2]));
    }
    tree.prune();
    attach(*grid, meta);
    grid->insertMeta("plume_checksum2", openvdb::StringMetadata(hex16(checksumOf(*grid))));
    return grid;
}

KdeBlocks fromGrids(const openvdb::FloatGrid& density, const openvdb::Vec3SGrid* gradient) {
    KdeBlocks out;
    constexpr std::size_t V = KdeBlocks::kVoxels;
    // Sized once: growing by doubling copied every block again and left up to half of each
    // vector allocated but untouched (what a memory budget counts). The streaming cache loads this.
    const std::size_t leaves = density.tree().leafCount();
    out.origins.reserve(leaves);
    out.density.reserve(leaves * V);
    if (gradient) out.gradient.reserve(3 * leaves * V);
    // Whole leaf buffers: the writer leaves inactive voxels at the background (0), and for
    // entries checked by plume_checksum2 the buffers are covered whole; inactive voxels are
    // zeroed anyway, so an entry checked by the older checksum (active voxels only) cannot
    // bring in stray values.
    for (auto leaf = density.tree().cbeginLeaf(); leaf; ++leaf) {
        const openvdb::Coord o = leaf->origin();
        out.origins.push_back({o.x(), o.y(), o.z()});
        const std::size_t base = out.density.size();
        const auto& mask = leaf->getValueMask();
        const bool full = mask.isOn();
        out.density.resize(base + V);
        float* rho = out.density.data() + base;
        std::memcpy(rho, leaf->buffer().data(), V * sizeof(float));
        float top = 0;
        for (std::size_t v = 0; v < V; ++v) {
            if (!full && !mask.isOn(openvdb::Index(v))) rho[v] = 0.0f;
            top = std::max(top, rho[v]);
        }
        out.activeVoxels += leaf->onVoxelCount();
        out.maxDensity = std::max(out.maxDensity, double(top));
        if (!gradient) continue;
        out.gradient.resize(3 * (base + V), 0.0f);
        if (const auto* g = gradient->tree().probeConstLeaf(o)) {
            float* dst = out.gradient.data() + 3 * base;
            std::memcpy(dst, g->buffer().data(), 3 * V * sizeof(float));
            const auto& gm = g->getValueMask();
            if (!gm.isOn())
                for (std::size_t v = 0; v < V; ++v)
                    if (!gm.isOn(openvdb::Index(v)))
                        dst[3 * v] = dst[3 * v + 1] = dst[3 * v + 2] = 0.0f;
        }
    }
    return out;
}

GridFrame frameOf(const openvdb::GridBase& grid) {
    const openvdb::Vec3d o = grid.transform().indexToWorld(openvdb::Vec3d(0.0));
    int k = 0;
    if (const auto m = grid.getMetadata<openvdb::Int64Metadata>("plume_world_scale_log2"))
        k = int(m->value());
    return {{std::ldexp(o.x(), -k), std::ldexp(o.y(), -k), std::ldexp(o.z(), -k)},
            std::ldexp(grid.transform().voxelSize().x(), -k)};
}

BakeMetadata metadataOf(const openvdb::GridBase& grid) {
    BakeMetadata m;
    m.step = required<std::int64_t>(grid, "plume_step");
    m.time = required<double>(grid, "plume_time");
    m.radius = required<double>(grid, "plume_radius");
    m.k = required<double>(grid, "plume_k");
    m.voxelSize = required<double>(grid, "plume_voxel_size");
    m.maxDensity = required<double>(grid, "plume_max_density");
    m.particles = std::uint64_t(required<std::int64_t>(grid, "plume_particles"));
    m.version = required<std::string>(grid, "plume_version");
    m.source = required<std::string>(grid, "plume_source");
    return m;
}

std::uint64_t gridChecksum(const openvdb::FloatGrid& grid) {
    return checksumOf(grid);
}
std::uint64_t gridChecksum(const openvdb::Vec3SGrid& grid) {
    return checksumOf(grid);
}
void verifyChecksum(const openvdb::FloatGrid& grid) {
    verify(grid);
}
void verifyChecksum(const openvdb::Vec3SGrid& grid) {
    verify(grid);
}

}  // namespace plume::cache
