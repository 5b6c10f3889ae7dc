// SPDX-License-Identifier: MIT
#include "plume/cache/Arrows.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "AtomicFile.h"
#include "BinaryEntry.h"
#include "plume/Check.h"
#include "plume/Error.h"
#include "plume/Hash.h"

namespace plume::cache {

namespace fs = std::filesystem;

kernels::Pathlines matchPathlines(const std::vector<const ingest::ParticleStep*>& steps,
                                  const std::array<double, 3>& frameOrigin, std::size_t* missing) {
    kernels::Pathlines out;
    out.window = steps.size();
    if (missing) *missing = 0;
    if (steps.empty()) return out;
    const ingest::ParticleStep& current = *steps.back();
    const std::size_t n = current.count();
    // Per step of the window, (id, row) sorted by id: one binary search per current particle.
    // A repeated id is refused: skipping it would still draw the others, but an id that names
    // two particles in one step may name a different pair (or none) in the next, and every
    // pathline through such a file is suspect.
    std::vector<std::vector<std::pair<std::int64_t, std::uint32_t>>> byId(steps.size());
    for (std::size_t s = 0; s < steps.size(); ++s) {
        const ingest::ParticleStep& st = *steps[s];
        PLUME_CHECK_EQ(st.ids.size(),
                       st.count());  // the assembler always fills ids (ParticleStep.h)
        auto& v = byId[s];
        v.resize(st.count());
        for (std::size_t r = 0; r < st.count(); ++r) v[r] = {st.ids[r], std::uint32_t(r)};
        std::sort(v.begin(), v.end());
        std::size_t repeated = 0;
        for (std::size_t r = 1; r < v.size(); ++r) repeated += v[r].first == v[r - 1].first;
        if (repeated > 0)
            throw plume::Error("step " + std::to_string(st.index) + ": " +
                               std::to_string(repeated) + " of " + std::to_string(st.count()) +
                               " particles repeat an id of that step, so ids do not identify "
                               "particles: no trajectories (arrows) for this file");
    }
    auto rowOf = [&](std::size_t s, std::int64_t id) -> std::int64_t {
        const auto& v = byId[s];
        auto it =
            std::lower_bound(v.begin(), v.end(), std::pair<std::int64_t, std::uint32_t>{id, 0});
        if (it == v.end() || it->first != id) return -1;
        return it->second;
    };
    std::vector<std::array<double, 3>> shift(steps.size());
    for (std::size_t s = 0; s < steps.size(); ++s)
        for (std::size_t a = 0; a < 3; ++a) shift[s][a] = steps[s]->origin[int(a)] - frameOrigin[a];
    out.xyz.reserve(3 * steps.size() * n);
    std::vector<std::int64_t> rows(steps.size());
    std::size_t skipped = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const std::int64_t id = current.ids[i];
        bool ok = true;
        for (std::size_t s = 0; s < steps.size() && ok; ++s) ok = (rows[s] = rowOf(s, id)) >= 0;
        if (!ok) {
            ++skipped;
            continue;
        }
        for (std::size_t s = 0; s < steps.size(); ++s) {
            const float* o = &steps[s]->offsets[3 * std::size_t(rows[s])];
            for (std::size_t a = 0; a < 3; ++a)
                out.xyz.push_back(float(shift[s][a] + double(o[a])));
        }
    }
    if (missing) *missing = skipped;
    return out;
}

TrajectoryArrows arrowsFromPathlines(const kernels::Pathlines& p, const ArrowParams& params,
                                     std::size_t missing) {
    TrajectoryArrows a;
    a.params = params;
    a.window = p.window;
    a.pathlines = p.count();
    a.missing = missing;
    if (p.window < 2) return a;  // no history yet (the first step): no arrows
    const kernels::Clusters c =
        kernels::clusterPathlines(p, {params.threshold, params.minLength, params.minClusterSize});
    a.tooShort = c.tooShort;
    a.clusters = c.reference.size();
    a.droppedClusters = c.reference.size() - c.kept.size();
    a.inDroppedClusters = c.inDropped;
    a.xyz.reserve(c.kept.size() * 3 * p.window);
    for (std::uint32_t k : c.kept) {
        const float* q = &p.xyz[std::size_t(c.reference[k]) * 3 * p.window];
        a.xyz.insert(a.xyz.end(), q, q + 3 * p.window);
        a.members.push_back(c.size[k]);
    }
    return a;
}

namespace {

constexpr std::uint32_t kVersion = 1;

std::uint64_t paramsHash(const ArrowParams& p) {
    const double v[4] = {double(p.window), p.minLength, p.threshold, double(p.minClusterSize)};
    return fnv1a(v, sizeof v);
}

}  // namespace

std::size_t writeArrows(const fs::path& path, const TrajectoryArrows& a, std::uint64_t key) {
    ByteWriter w;
    w.put(kVersion), w.put(std::uint32_t(0)), w.put(key);
    w.put(std::uint64_t(a.params.window)), w.put(a.params.minLength), w.put(a.params.threshold);
    w.put(std::uint64_t(a.params.minClusterSize));
    for (std::size_t v : {a.window, a.count(), a.pathlines, a.missing, a.tooShort, a.clusters,
                          a.droppedClusters, a.inDroppedClusters})
        w.put(std::uint64_t(v));
    w.putAll(a.xyz), w.putAll(a.members);
    return writeEntry(path, EntryKind::Arrows, w.bytes,
                      R"({"product":"arrows","key":")" + hex16(key) + "\"}");
}

TrajectoryArrows readArrows(const fs::path& path, std::uint64_t key) {
    try {
        const std::string bytes = readEntry(path, EntryKind::Arrows).payload;
        ByteReader r{bytes};
        if (r.get<std::uint32_t>() != kVersion) throw plume::Error("another format version");
        (void)r.get<std::uint32_t>();
        if (r.get<std::uint64_t>() != key)
            throw plume::Error("made for another source, step or parameters");
        TrajectoryArrows a;
        a.params.window = std::size_t(r.get<std::uint64_t>());
        a.params.minLength = r.get<double>();
        a.params.threshold = r.get<double>();
        a.params.minClusterSize = std::size_t(r.get<std::uint64_t>());
        a.window = std::size_t(r.get<std::uint64_t>());
        const std::uint64_t count = r.get<std::uint64_t>();
        for (std::size_t* v : {&a.pathlines, &a.missing, &a.tooShort, &a.clusters,
                               &a.droppedClusters, &a.inDroppedClusters})
            *v = std::size_t(r.get<std::uint64_t>());
        if (a.window > 1024) throw plume::Error("implausible window");
        r.getAll(a.xyz, count * 3 * a.window);
        r.getAll(a.members, count);
        if (r.at != bytes.size()) throw plume::Error("trailing bytes");
        return a;
    } catch (const std::exception& e) {
        throw plume::Error(path.string() + ": " + e.what());
    }
}

ArrowBaker::ArrowBaker(const ingest::Dataset& dataset, const ingest::BakePlan& plan,
                       ArrowParams params, DiskCache* disk)
    : mDataset(dataset),
      mFrameOrigin(plan.frameOrigin),
      mDensityParams{plan.radius, plan.voxelSize, plan.frameOrigin},
      mParams(params),
      mDisk(disk) {
    if (params.window < 2 || params.window > 64)
        throw plume::Error("arrows: the window must hold 2 to 64 steps");
    if (!(params.threshold >= 0) || !(params.minLength >= 0))
        throw plume::Error("arrows: the threshold and the minimum length must be numbers >= 0");
}

std::string ArrowBaker::key() const {
    return hex16(paramsHash(mParams));
}

fs::path ArrowBaker::entryPath(std::size_t i) const {
    char name[64];
    std::snprintf(name, sizeof name, "step%06zu.arrows-%s.bin", i, key().c_str());
    const fs::path root = mDisk ? mDisk->root() : fs::path();
    return DiskCache(root).folder(mDataset.source(), mDensityParams) / name;
}

namespace {

std::uint64_t entryKey(const ingest::SourceIdentity& source, std::size_t step,
                       const ArrowParams& p) {
    const std::string key = source.key();
    std::uint64_t h = fnv1a(key.data(), key.size());
    const std::uint64_t s = step, ph = paramsHash(p);
    h = fnv1a(&s, sizeof s, h);
    return fnv1a(&ph, sizeof ph, h);
}

}  // namespace

std::optional<TrajectoryArrows> ArrowBaker::load(std::size_t i,
                                                 std::vector<std::string>* warnings) const {
    if (!mDisk) return std::nullopt;
    const fs::path path = entryPath(i);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return std::nullopt;
    try {
        TrajectoryArrows a = readArrows(path, entryKey(mDataset.source(), i, mParams));
        ++mLoaded;
        return a;
    } catch (const std::exception& e) {
        if (warnings)
            warnings->push_back(std::string(e.what()) + ": unusable arrows entry, recomputing");
        return std::nullopt;
    }
}

TrajectoryArrows ArrowBaker::cluster(std::size_t i, std::vector<std::string>* warnings) {
    const auto t0 = std::chrono::steady_clock::now();
    if (i >= mDataset.stepCount())
        throw plume::Error("arrows: step " + std::to_string(i) + " is beyond the last step " +
                           std::to_string(mDataset.stepCount() - 1));
    const std::size_t window = std::min(mParams.window, i + 1);
    mSteps.resize(window);
    std::vector<const ingest::ParticleStep*> steps;
    ingest::ReadRequest ids;  // positions and ids only
    for (std::size_t s = 0; s < window; ++s) {
        mDataset.readStep(i + 1 - window + s, ids, mSteps[s]);
        if (warnings)
            warnings->insert(warnings->end(), mSteps[s].warnings.begin(), mSteps[s].warnings.end());
        steps.push_back(&mSteps[s]);
    }
    std::size_t missing = 0;
    const kernels::Pathlines p = matchPathlines(steps, mFrameOrigin, &missing);
    TrajectoryArrows a = arrowsFromPathlines(p, mParams, missing);
    a.params = mParams;
    ++mComputed;
    mLastSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return a;
}

std::size_t ArrowBaker::store(std::size_t i, const TrajectoryArrows& a) const {
    return mDisk ? writeArrows(entryPath(i), a, entryKey(mDataset.source(), i, mParams)) : 0;
}

TrajectoryArrows ArrowBaker::compute(std::size_t i, std::vector<std::string>* warnings) {
    TrajectoryArrows a = cluster(i, warnings);
    if (mDisk) mDisk->guardWrite([&] { return store(i, a); }, warnings);
    return a;
}

TrajectoryArrows ArrowBaker::get(std::size_t i, std::vector<std::string>* warnings) {
    if (auto a = load(i, warnings)) return std::move(*a);
    return compute(i, warnings);
}

}  // namespace plume::cache
