// SPDX-License-Identifier: MIT
// The preview entry (stepNNNNNN.preview-KEY.bin): the brick payload of BrickEntry.h (u16) in the
// envelope with its own kind, and a meta record that names the plan, the step, the sample and
// the voxel; checked field by field before the bricks are used.
#include "plume/cache/Preview.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "BinaryEntry.h"
#include "BrickEntry.h"
#include "plume/Error.h"
#include "plume/Version.h"
#include "plume/cache/DiskCache.h"

namespace plume::cache {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

constexpr TexelFormat kFormat = TexelFormat::U16;  // as the exact step's default: uploads alike

DensityParams paramsOf(const ingest::BakePlan& p) {
    return {p.radius, p.voxelSize, p.frameOrigin};
}

}  // namespace

std::size_t PreviewParams::strideFor(std::size_t rows) const noexcept {
    if (stride) return stride;
    return std::clamp<std::size_t>(rows / kAutoRows, 1, kAutoMaxStride);
}

std::string PreviewParams::key(std::size_t s) const {
    return "s" + std::to_string(s) + "-v" + std::to_string(voxelFactor);
}

std::string everyNthRow(std::size_t s) {
    return s == 1   ? "every row"
           : s == 2 ? "every 2nd row"
           : s == 3 ? "every 3rd row"
                    : "every " + std::to_string(s) + "th row";
}

std::string PreviewParams::describe() const {
    const std::string voxel =
        ", voxel " + (voxelFactor == 1 ? "" : std::to_string(voxelFactor)) + "h";
    if (stride) return everyNthRow(stride) + voxel;
    return "automatic stride (a sample of " + std::to_string(kAutoRows) + " rows, at most " +
           everyNthRow(kAutoMaxStride) + ")" + voxel;
}

std::optional<std::string> PreviewParams::problem() const {
    if (stride > 4096)
        return "the preview's stride " + std::to_string(stride) +
               " is outside 1..4096 (0: automatic)";
    if (voxelFactor < 1 || voxelFactor > 8)
        return "the preview's voxel factor " + std::to_string(voxelFactor) + " is outside 1..8";
    return std::nullopt;
}

PreviewBaker::PreviewBaker(const ingest::Dataset& dataset, ingest::BakePlan plan,
                           PreviewParams params, DiskCache* disk, kernels::Backend backend)
    : mDataset(dataset), mPlan(std::move(plan)), mParams(params), mDisk(disk), mBackend(backend) {
    if (const auto why = mParams.problem()) throw plume::Error(*why);
}

double PreviewBaker::voxelSize() const noexcept {
    return mPlan.voxelSize * mParams.voxelFactor;
}

fs::path PreviewBaker::path(std::size_t i) const {
    if (!mDisk) return {};
    char name[80];
    const std::string key = mParams.key(mParams.strideFor(mDataset.step(i).count));
    std::snprintf(name, sizeof name, "step%06zu.preview-%s.bin", i, key.c_str());
    return mDisk->folder(mDataset.source(), paramsOf(mPlan)) / name;
}

PreviewOutcome PreviewBaker::get(std::size_t i) const {
    PreviewOutcome out;
    const auto t0 = std::chrono::steady_clock::now();
    if (auto hit = load(i, out)) {
        out.step = std::move(*hit);
        out.fromDisk = true;
        out.loadSeconds = since(t0);
        return out;
    }
    bake(i, out);
    if (mDisk && !out.step.bricks->empty()) {
        const auto tw = std::chrono::steady_clock::now();
        const ingest::SourceIdentity source = mDataset.source();
        out.bytesWritten = mDisk->guardWrite(
            [&] {
                json meta = json::parse(mDisk->entryMeta(source, paramsOf(mPlan), i,
                                                         "preview-" + mParams.key(out.stride)));
                const kernels::BakeMetadata& m = out.step.meta;
                meta["stepCount"] = mDataset.stepCount();
                meta["maxDensity"] = m.maxDensity;
                meta["time"] = m.time;
                meta["k"] = m.k;
                meta["particles"] = m.particles;
                meta["declared"] = out.declared;
                meta["sampled"] = out.sampled;
                meta["stride"] = out.stride;
                meta["voxelFactor"] = mParams.voxelFactor;
                return writeEntry(path(i), EntryKind::Preview, brickPayload(*out.step.bricks),
                                  meta.dump());
            },
            &out.warnings);
        out.writeSeconds = since(tw);
    }
    return out;
}

std::optional<BakedStep> PreviewBaker::load(std::size_t i, PreviewOutcome& out) const {
    if (!mDisk) return std::nullopt;
    const fs::path file = path(i);
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) return std::nullopt;
    try {
        const EntryBytes e = readEntry(file, EntryKind::Preview);  // every byte verified first
        json m;
        try {
            m = json::parse(e.meta);
        } catch (const json::exception&) {
            throw plume::Error("its metadata is not JSON");
        }
        const ingest::SourceIdentity source = mDataset.source();
        if (m.at("source").get<std::string>() != source.key())
            throw plume::Error("baked from another source");
        if (m.at("step").get<std::size_t>() != i || m.at("radius").get<double>() != mPlan.radius ||
            m.at("voxelSize").get<double>() != mPlan.voxelSize ||
            m.at("frameOrigin").get<std::array<double, 3>>() != mPlan.frameOrigin ||
            m.at("stride").get<std::size_t>() != mParams.strideFor(mDataset.step(i).count) ||
            m.at("voxelFactor").get<int>() != mParams.voxelFactor)
            throw plume::Error("made for another step, plan or sample");
        BakedStep s;
        s.bricks = parseBrickPayload(e.payload, kFormat);
        if (s.bricks->voxelSize != voxelSize() || s.bricks->origin != mPlan.frameOrigin)
            throw plume::Error("its bricks do not match its record");
        s.bricks->opacityVoxel = mPlan.voxelSize;
        s.frame = {mPlan.frameOrigin, voxelSize()};
        kernels::BakeMetadata& md = s.meta;
        md.step = std::int64_t(i);
        md.time = m.at("time").get<double>();
        md.radius = mPlan.radius;
        md.k = m.at("k").get<double>();
        md.voxelSize = voxelSize();
        md.maxDensity = m.at("maxDensity").get<double>();
        md.particles = m.at("particles").get<std::uint64_t>();
        md.version = m.at("version").get<std::string>();
        md.source = source.key();
        out.declared = m.at("declared").get<std::size_t>();
        out.stride = m.at("stride").get<std::size_t>();
        out.sampled = m.at("sampled").get<std::size_t>();
        out.scale = out.sampled ? double(out.declared) / double(out.sampled) : 1.0;
        return s;
    } catch (const std::exception& e) {
        out.warnings.push_back(file.string() + ": unusable preview entry, rebaking: " + e.what());
        return std::nullopt;
    }
}

void PreviewBaker::bake(std::size_t i, PreviewOutcome& out) const {
    const auto t0 = std::chrono::steady_clock::now();
    out.declared = mDataset.step(i).count;
    out.stride = mParams.strideFor(out.declared);
    ingest::ReadRequest request;
    request.ids = false;
    request.stride = out.stride;
    const ingest::ParticleStep rows = mDataset.readStep(i, request);
    std::vector<float> xyz;
    ingest::bakeInput(rows, mPlan, xyz);
    out.readSeconds = since(t0);
    out.warnings.insert(out.warnings.end(), rows.warnings.begin(), rows.warnings.end());
    out.sampled = (out.declared + out.stride - 1) / out.stride;
    out.scale = out.sampled ? double(out.declared) / double(out.sampled) : 1.0;

    const auto t1 = std::chrono::steady_clock::now();
    kernels::KdeSettings settings = mPlan.settings(false);
    settings.voxelSize = voxelSize();
    kernels::BakeOutcome baked = kernels::bake(mBackend, xyz, settings);
    ++mBakes;
    kernels::KdeBlocks& b = baked.blocks;
    for (float& rho : b.density) rho = float(double(rho) * out.scale);  // N / n: the same density
    b.maxDensity *= out.scale;
    BakedStep& s = out.step;
    s.frame = {mPlan.frameOrigin, voxelSize()};
    s.bricks = quantise(buildBrickVolume(b, s.frame), kFormat, b.maxDensity);
    s.bricks->opacityVoxel = mPlan.voxelSize;  // drawn as opaque as the exact step
    kernels::BakeMetadata& md = s.meta;
    md.step = std::int64_t(i);
    md.time = rows.time;
    md.radius = mPlan.radius;
    md.k = mPlan.k;
    md.voxelSize = voxelSize();
    md.maxDensity = b.maxDensity;
    md.particles = rows.count() - baked.skipped;
    md.version = plume::versionString();
    md.source = mDataset.source().key();
    out.bakeSeconds = since(t1);
}

}  // namespace plume::cache
