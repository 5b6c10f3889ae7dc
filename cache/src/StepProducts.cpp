// SPDX-License-Identifier: MIT
#include "StepProducts.h"

#include <chrono>
#include <mutex>

#include "plume/Error.h"
#include "plume/cache/Arrows.h"

namespace plume::cache {

namespace {

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::size_t blockBytes(const kernels::KdeBlocks& b) {
    return b.origins.capacity() * sizeof(b.origins[0]) +
           (b.density.capacity() + b.gradient.capacity()) * sizeof(float);
}

/// The density the disk cache loaded (either form), into the step being assembled.
bool take(BakedStep&& hit, StepInput& in) {
    BakedStep& s = in.assembled;
    s.blocks = std::move(hit.blocks);
    s.bricks = std::move(hit.bricks);
    s.frame = hit.frame;
    s.meta = std::move(hit.meta);
    s.hasGradient = hit.hasGradient;
    in.densityLoaded = true;
    return true;
}

/// Eq. 1 and, when asked for, eq. 2: one product, because both come from one pass over the
/// particles and the gradient's entry holds the density's leaves. A gradient asked for after the
/// density was stored rebakes both and writes the gradient alone.
class DensityProduct final : public StepProduct {
  public:
    ProductKind kind() const noexcept override { return ProductKind::Density; }
    std::string key() const override { return "kde"; }  // the folder: radius, voxel, frame origin

    bool load(const StepContext& c, StepInput& in) const override {
        if (!c.disk) return false;
        if (c.request.bricks) {
            auto hit =
                c.disk->loadBricks(in.source, c.params, in.step, *c.request.bricks, &in.warnings);
            return hit && take(std::move(*hit), in);
        }
        auto hit = c.disk->load(in.source, c.params, in.step, c.request.gradient, &in.warnings);
        if (!hit) {
            in.densityOnDisk =
                c.request.gradient && c.disk->load(in.source, c.params, in.step, false, nullptr);
            return false;
        }
        return take(std::move(*hit), in);
    }
    void needs(const StepContext&, const StepInput&, ReadNeeds& n) const override {
        n.rows = n.positions = true;
    }
    bool read(StepContext&, const ingest::ParticleStep*, StepInput&) override { return false; }

    void compute(StepContext& c, StepInput& in, StepOutcome& out) const override {
        const auto t0 = std::chrono::steady_clock::now();
        const kernels::KdeSettings settings = c.plan.settings(c.request.gradient);
        kernels::BakeOutcome baked;
        if (in.streamed) {  // within the bound: streamed, in slabs when it must (TiledBake.h)
            TiledBake t = in.prebaked ? std::move(*in.prebaked)
                                      : bakeBounded(c.dataset, in.step, c.plan, settings, c.backend,
                                                    c.memoryBytes, c.memoryFlag);
            in.prebaked.reset();
            baked = std::move(t.baked);
            in.time = t.step.time;
            in.count = t.step.count;
            in.droppedNonFinite = t.step.droppedNonFinite;
            out.warnings.insert(out.warnings.end(), t.step.warnings.begin(), t.step.warnings.end());
            out.readSeconds += t.stats.readSeconds;
            out.bounded = t.stats;
        } else {
            baked = kernels::bake(c.backend, in.xyz, settings);
        }
        ++c.counters.densityBakes;
        if (settings.gradient) ++c.counters.gradientBakes;
        out.bakeSeconds = out.bounded ? out.bounded->bakeSeconds : since(t0);
        out.backend = baked.used;
        out.device = baked.device;
        out.dropped += baked.skipped;  // finishMeta adds the read's drops and sets the count
        if (baked.skipped)
            out.warnings.push_back(
                "step " + std::to_string(in.step) + ": " + std::to_string(baked.skipped) +
                " particles lie too far from the grid frame to be placed (beyond "
                "2^23 voxels) and were skipped");
        out.step.blocks = std::move(baked.blocks);
        out.step.hasGradient = c.request.gradient;
        out.step.meta.maxDensity = out.step.blocks.maxDensity;
        if (c.request.bricks) {  // the blocks stay for the products after this one (AO); StepBaker
                                 // drops them
            const auto t1 = std::chrono::steady_clock::now();
            out.step.bricks =
                quantise(buildBrickVolume(out.step.blocks, {c.plan.frameOrigin, c.plan.voxelSize}),
                         *c.request.bricks, out.step.meta.maxDensity);
            out.bricksSeconds = since(t1);
            out.bakeSeconds += out.bricksSeconds;
        }
    }
    std::size_t store(const StepContext& c, const StepStore& what,
                      const BakedStep& step) const override {
        if (c.request.bricks)
            return c.disk->storeBricks(what.source, c.params, c.dataset.stepCount(), step);
        return c.disk->store(what.source, c.params, c.dataset.stepCount(), step, what.writeDensity);
    }
    std::size_t bytes(const BakedStep& step) const override {
        return blockBytes(step.blocks) +
               (step.bricks ? step.bricks->bytes() - sizeof(BrickVolume) : 0);
    }
};

/// The particles themselves: never on disk (the HDF5 file is their cache).
class ParticleProduct final : public StepProduct {
  public:
    ProductKind kind() const noexcept override { return ProductKind::Particles; }
    std::string key() const override { return ""; }
    bool load(const StepContext&, StepInput&) const override { return false; }
    void needs(const StepContext& c, const StepInput&, ReadNeeds& n) const override {
        n.rows = true;
        for (std::string& a : attributesToRead(*c.request.particles))
            n.attributes.push_back(std::move(a));
    }
    bool read(StepContext& c, const ingest::ParticleStep* rows, StepInput& in) override {
        const ingest::BakePlan& p = c.plan;
        in.assembled.particles = makeParticleSet(*rows, *c.request.particles, p.frameOrigin,
                                                 float(p.k > 0 ? p.radius / p.k : p.radius));
        ++c.counters.particleProducts;
        return true;
    }
    void compute(StepContext&, StepInput&, StepOutcome&) const override {}
    std::size_t store(const StepContext&, const StepStore&, const BakedStep&) const override {
        return 0;
    }
    std::size_t bytes(const BakedStep& step) const override {
        return step.particles ? step.particles->bytes() - sizeof(ParticleSet) : 0;
    }
};

/// Ambient occlusion from the step's density, or (no density asked for) from one baked at the
/// AO voxel for it alone and dropped once used.
class OcclusionStepProduct final : public StepProduct {
  public:
    explicit OcclusionStepProduct(const OcclusionParams& p) : mParams(p) {}
    ProductKind kind() const noexcept override { return ProductKind::Occlusion; }
    std::string key() const override { return "ao-" + mParams.key(); }

    bool load(const StepContext& c, StepInput& in) const override {
        if (!c.disk) return false;
        in.assembled.occlusion =
            loadOcclusion(*c.disk, in.source, c.params, mParams, in.step, &in.warnings);
        return in.assembled.occlusion.has_value();
    }
    void needs(const StepContext& c, const StepInput& in, ReadNeeds& n) const override {
        if (!fromStepBlocks(c, in))
            n.rows = n.positions = true;  // its own density from the positions
    }
    bool read(StepContext&, const ingest::ParticleStep*, StepInput&) override { return false; }

    void compute(StepContext& c, StepInput& in, StepOutcome& out) const override {
        const auto t0 = std::chrono::steady_clock::now();
        kernels::OcclusionGrid grid;
        if (fromStepBlocks(c, in)) {  // computed or loaded before this product
            grid = kernels::bakeOcclusion(out.step.blocks, {c.plan.frameOrigin, c.plan.voxelSize},
                                          mParams.settings());
        } else {
            // Its own: at the AO's voxel, or (the step's bricks were loaded: no blocks to read)
            // the step's density baked again exactly as the density product bakes it.
            const double h =
                c.request.density ? c.params.voxelSize : occlusionDensityVoxel(c.params, mParams);
            kernels::KdeSettings s = c.plan.settings(false);
            s.voxelSize = h;
            const kernels::BakeOutcome d = kernels::bake(c.backend, in.xyz, s);
            ++c.counters.occlusionDensityBakes;
            grid = kernels::bakeOcclusion(d.blocks, {c.plan.frameOrigin, h}, mParams.settings());
        }
        ++c.counters.occlusionBakes;
        out.occlusionSeconds = since(t0);
        out.step.occlusion = std::move(grid);
    }
    std::size_t store(const StepContext& c, const StepStore& what,
                      const BakedStep& step) const override {
        return storeOcclusion(*c.disk, what.source, c.params, mParams, what.step, *step.occlusion);
    }
    std::size_t bytes(const BakedStep& step) const override {
        return step.occlusion ? step.occlusion->bytes() - sizeof(kernels::OcclusionGrid) : 0;
    }

  private:
    OcclusionParams mParams;
    /// From the step's blocks (baked or loaded before this product), not a density of its own.
    static bool fromStepBlocks(const StepContext& c, const StepInput& in) {
        return c.request.density && !(c.request.bricks && in.densityLoaded);
    }
};

/// Trajectory arrows: clustered pathlines over a window of steps, read by the product itself
/// on the reading thread. A window that cannot be read leaves the step without arrows (a
/// warning), not without a picture.
class ArrowStepProduct final : public StepProduct {
  public:
    explicit ArrowStepProduct(const StepContext& c)
        : mBaker(c.dataset, c.plan, *c.request.arrows, c.disk) {}
    ProductKind kind() const noexcept override { return ProductKind::Arrows; }
    std::string key() const override { return "arrows-" + mBaker.key(); }

    bool load(const StepContext&, StepInput& in) const override {
        in.assembled.arrows = mBaker.load(in.step, &in.warnings);
        return in.assembled.arrows.has_value();
    }
    void needs(const StepContext&, const StepInput&, ReadNeeds&) const override {
    }  // its window, itself
    bool read(StepContext& c, const ingest::ParticleStep*, StepInput& in) override {
        std::lock_guard lk(mMutex);  // the window's buffers
        try {
            in.assembled.arrows = mBaker.cluster(in.step, &in.warnings);
            ++c.counters.arrowComputations;
        } catch (const std::exception& e) {
            in.warnings.push_back("step " + std::to_string(in.step) +
                                  ": no trajectory arrows: " + e.what());
        }
        return true;
    }
    void compute(StepContext&, StepInput&, StepOutcome&) const override {}
    std::size_t store(const StepContext&, const StepStore& what,
                      const BakedStep& step) const override {
        return step.arrows ? mBaker.store(what.step, *step.arrows) : 0;
    }
    std::size_t bytes(const BakedStep& step) const override {
        return step.arrows ? step.arrows->bytes() - sizeof(TrajectoryArrows) : 0;
    }

  private:
    ArrowBaker mBaker;
    std::mutex mMutex;
};

}  // namespace

std::vector<std::unique_ptr<StepProduct>> makeProducts(const StepContext& c) {
    std::vector<std::unique_ptr<StepProduct>> p;
    const ProductRequest& r = c.request;
    if (r.density) p.push_back(std::make_unique<DensityProduct>());
    if (r.particles) p.push_back(std::make_unique<ParticleProduct>());
    if (r.occlusion) p.push_back(std::make_unique<OcclusionStepProduct>(*r.occlusion));
    if (r.arrows) p.push_back(std::make_unique<ArrowStepProduct>(c));
    return p;
}

}  // namespace plume::cache
