// SPDX-License-Identifier: MIT
#include "plume/cache/StepBaker.h"

#include <algorithm>
#include <chrono>

#include "StepProducts.h"
#include "plume/Error.h"
#include "plume/Version.h"

namespace plume::cache {

namespace {

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

constexpr std::uint32_t bit(std::size_t k) {
    return std::uint32_t(1) << k;
}

}  // namespace

StepBaker::StepBaker(const ingest::Dataset& dataset, ingest::BakePlan plan,
                     StepBakerOptions options, DiskCache* disk)
    : mDataset(dataset), mOptions(std::move(options)), mDisk(disk) {
    if (const auto why = mOptions.products.problem()) throw plume::Error(*why);
    // The AO comes from the step's density when there is one, else from its own: say which in its
    // key.
    if (mOptions.products.occlusion)
        mOptions.products.occlusion->fromStepDensity = mOptions.products.density;
    const DensityParams p{plan.radius, plan.voxelSize, plan.frameOrigin};
    mContext.reset(new StepContext{
        dataset, std::move(plan), p, disk, mOptions.backend, mOptions.products, {}});
    mContext->memoryBytes = mOptions.memoryBytes;
    mContext->memoryFlag = mOptions.memoryFlag;
    mProducts = makeProducts(*mContext);
    for (std::size_t k = 0; k < mProducts.size(); ++k)
        if (!mProducts[k]->key().empty()) mStorable |= bit(k);
}

StepBaker::~StepBaker() = default;
StepBaker::StepBaker(StepBaker&&) noexcept = default;

const ingest::BakePlan& StepBaker::plan() const noexcept {
    return mContext->plan;
}
DensityParams StepBaker::params() const noexcept {
    return mContext->params;
}

std::size_t StepBaker::densityBakes() const noexcept {
    return mContext->counters.densityBakes;
}
std::size_t StepBaker::gradientBakes() const noexcept {
    return mContext->counters.gradientBakes;
}
std::size_t StepBaker::particleProducts() const noexcept {
    return mContext->counters.particleProducts;
}
std::size_t StepBaker::occlusionBakes() const noexcept {
    return mContext->counters.occlusionBakes;
}
std::size_t StepBaker::occlusionDensityBakes() const noexcept {
    return mContext->counters.occlusionDensityBakes;
}
std::size_t StepBaker::arrowComputations() const noexcept {
    return mContext->counters.arrowComputations;
}

std::vector<std::pair<ProductKind, std::size_t>> StepBaker::productBytes(
    const BakedStep& step) const {
    std::vector<std::pair<ProductKind, std::size_t>> out;
    for (const auto& p : mProducts) out.emplace_back(p->kind(), p->bytes(step));
    return out;
}

std::vector<std::string> StepBaker::productKeys() const {
    std::vector<std::string> out;
    for (const auto& p : mProducts) out.push_back(p->key());
    return out;
}

StepOutcome StepBaker::get(std::size_t i) {
    if (auto hit = load(i, mInput)) return std::move(*hit);
    read(i, mInput);
    return bake(mInput);
}

void StepBaker::start(std::size_t i, StepInput& in) const {
    in.step = i;
    in.source = mDataset.source();
    in.assembled = BakedStep{};
    in.loaded = in.made = 0;
    in.densityOnDisk = in.densityLoaded = in.streamed = false;
    in.prebaked.reset();
    in.time = 0;
    in.count = in.droppedNonFinite = 0;
    in.readSeconds = in.loadSeconds = 0;
    in.warnings.clear();
}

std::optional<StepOutcome> StepBaker::load(std::size_t i, StepInput& in) const {
    start(i, in);
    if (!mDisk || mOptions.force) return std::nullopt;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < mProducts.size(); ++k)
        if (mProducts[k]->load(*mContext, in)) in.loaded |= bit(k);
    in.loadSeconds = since(t0);
    // Whole from disk only with the density: without one, the step's time and counts come from its
    // rows.
    if (in.loaded != all() || !in.densityLoaded) return std::nullopt;
    StepOutcome out;
    out.step = std::move(in.assembled);
    in.assembled = BakedStep{};
    out.fromDisk = true;
    out.loadSeconds = in.loadSeconds;
    out.particles = out.step.meta.particles;
    out.warnings = std::move(in.warnings);
    in.warnings.clear();
    return out;
}

ReadNeedsSummary StepBaker::pending(const StepInput& in) const {
    ReadNeedsSummary p;
    for (std::size_t k = 0; k < mProducts.size(); ++k)
        if (!(in.loaded & bit(k))) {
            ReadNeeds own;
            mProducts[k]->needs(*mContext, in, own);
            if (own.rows && mProducts[k]->kind() != ProductKind::Density) p.onlyDensity = false;
            p.needs.rows = p.needs.rows || own.rows;
            p.needs.positions = p.needs.positions || own.positions;
            p.needs.attributes.insert(p.needs.attributes.end(), own.attributes.begin(),
                                      own.attributes.end());
        }
    return p;
}

bool StepBaker::streams(std::size_t i, const StepInput& in) const {
    return streams(i, pending(in));
}

bool StepBaker::streams(std::size_t i, const ReadNeedsSummary& p) const {
    // A step whose rows and bake would not fit the bound is streamed by the bake instead.
    return mOptions.memoryBytes > 0 && p.needs.positions && p.onlyDensity &&
           heldBakeBytes(double(mDataset.step(i).count), mContext->plan,
                         mOptions.products.gradient) > mOptions.memoryBytes;
}

TileCut StepBaker::cut(std::size_t i) const {
    return cutStep(mDataset, i, mContext->plan, mContext->plan.settings(mOptions.products.gradient),
                   mOptions.memoryBytes, mOptions.memoryFlag);
}

kernels::BakeOutcome StepBaker::bakeTile(std::size_t i, const TileCut& cut, std::size_t k,
                                         TiledBakeStats& stats) const {
    kernels::KdeSettings settings = mContext->plan.settings(mOptions.products.gradient);
    settings.limitFlag = mOptions.memoryFlag;
    return cache::bakeTile(mDataset, i, mContext->plan, settings, mOptions.backend, cut, k,
                           mOptions.memoryBytes, 0, stats);
}

StepOutcome StepBaker::finish(std::size_t i, StepInput& in, const TileCut& cut,
                              const TileFn& tiles) {
    read(i, in);  // starts afresh unless `in` holds step i's load (its warnings are kept)
    if (!in.streamed)
        throw plume::Error("step " + std::to_string(i) +
                           " is not baked within the bound here: its slabs cannot be merged");
    in.prebaked = mergeTiles(cut, tiles, mOptions.products.gradient, mOptions.memoryBytes,
                             mOptions.memoryFlag);
    return bake(in);
}

void StepBaker::read(std::size_t i, StepInput& in) {
    const auto t0 = std::chrono::steady_clock::now();
    if (in.step != i || in.source.path.empty()) start(i, in);  // read without load(): start afresh
    const ReadNeedsSummary wanted = pending(in);
    ReadNeeds needs = wanted.needs;
    in.streamed = streams(i, wanted);
    needs.rows = needs.rows || !in.densityLoaded;  // the step's time and counts
    // A grid beyond the plan's limit (deferred by the plan) is refused before the read; a
    // streamed bake bounds its slabs instead.
    if (needs.positions && !in.streamed && !mContext->plan.gridProblem.empty())
        throw plume::Error(mContext->plan.gridProblem);
    if (in.streamed) {
        in.xyz.clear();
        in.time = mDataset.step(i).time;  // the rest (counts, drops) from the bake's stream
    } else if (needs.rows) {
        ingest::ReadRequest request;
        for (const std::string& a : needs.attributes)
            if (std::find(request.attributes.begin(), request.attributes.end(), a) ==
                request.attributes.end())
                request.attributes.push_back(a);
        mDataset.readStep(i, request, mRows);
        if (needs.positions)
            ingest::bakeInput(mRows, mContext->plan, in.xyz);
        else
            in.xyz.clear();
        in.time = mRows.time;
        in.count = mRows.count();
        in.droppedNonFinite = mRows.droppedNonFinite;
        in.warnings.insert(in.warnings.end(), mRows.warnings.begin(), mRows.warnings.end());
    }
    for (std::size_t k = 0; k < mProducts.size(); ++k)
        if (!(in.loaded & bit(k)) &&
            mProducts[k]->read(*mContext, needs.rows ? &mRows : nullptr, in))
            in.made |= bit(k);
    in.readSeconds = since(t0);
}

StepOutcome StepBaker::bake(StepInput& in) const {
    StepOutcome out;
    out.readSeconds = in.readSeconds;
    out.loadSeconds = in.densityLoaded ? in.loadSeconds : 0;
    out.warnings = std::move(in.warnings);
    in.warnings.clear();
    out.step = std::move(in.assembled);
    in.assembled = BakedStep{};
    out.fromDisk = in.densityLoaded;
    std::uint32_t computed = in.made;
    for (std::size_t k = 0; k < mProducts.size(); ++k) {
        if ((in.loaded | in.made) & bit(k)) continue;
        mProducts[k]->compute(*mContext, in, out);
        computed |= bit(k);
    }
    // The compact form replaces the blocks it was built from once every product has used them.
    if (mOptions.products.bricks) out.step.blocks = kernels::KdeBlocks{};
    finishMeta(in, out);
    const StepStore what{in.source, in.step, computed & mStorable, !in.densityOnDisk};
    if (mDisk && what.products) {
        if (mOptions.deferStore) {
            out.pendingStore = what;
        } else {
            const auto t0 = std::chrono::steady_clock::now();
            out.bytesWritten = store(out.step, what, &out.warnings);
            out.writeSeconds = since(t0);
        }
    }
    return out;
}

void StepBaker::finishMeta(StepInput& in, StepOutcome& out) const {
    BakedStep& s = out.step;
    const std::size_t skipped = out.dropped;  // by the bake: too far from the frame
    out.dropped += in.droppedNonFinite;
    if (in.densityLoaded) {  // the entry's record
        out.particles = s.meta.particles;
        return;
    }
    const ingest::BakePlan& plan = mContext->plan;
    s.frame = {plan.frameOrigin, plan.voxelSize};
    s.meta.step = std::int64_t(in.step);
    s.meta.time = in.time;
    s.meta.radius = plan.radius;
    s.meta.k = plan.k;
    s.meta.voxelSize = plan.voxelSize;
    s.meta.particles = in.count - skipped;
    s.meta.version = plume::versionString();
    s.meta.source = in.source.key();
    out.particles = s.meta.particles;
}

std::size_t StepBaker::store(const BakedStep& step, const StepStore& pending,
                             std::vector<std::string>* warnings) const {
    if (!mDisk) return 0;
    std::size_t bytes = 0;
    for (std::size_t k = 0; k < mProducts.size(); ++k)
        if (pending.products & bit(k))
            bytes += mDisk->guardWrite(
                [&] { return mProducts[k]->store(*mContext, pending, step); }, warnings);
    return bytes;
}

}  // namespace plume::cache
