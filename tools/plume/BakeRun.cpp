// SPDX-License-Identifier: MIT
#include "BakeRun.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "plume/Bytes.h"
#include "plume/Error.h"

namespace plume::cli {

std::string humanCount(double v) {
    char buf[32];
    if (v >= 1e9)
        std::snprintf(buf, sizeof buf, "%.2f G", v / 1e9);
    else if (v >= 1e6)
        std::snprintf(buf, sizeof buf, "%.2f M", v / 1e6);
    else if (v >= 1e3)
        std::snprintf(buf, sizeof buf, "%.1f k", v / 1e3);
    else
        std::snprintf(buf, sizeof buf, "%.0f ", v);
    return buf;
}

namespace {

void progressBar(std::size_t done, std::size_t total, double particlesPerSecond, double eta) {
    constexpr int kWidth = 30;
    const int filled = int(double(kWidth) * double(done) / double(std::max<std::size_t>(total, 1)));
    std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu steps  %sparticles/s  ETA %.0f s   ", filled,
                 "##############################", kWidth - filled, "", done, total,
                 humanCount(particlesPerSecond).c_str(), eta);
    if (done == total) std::fprintf(stderr, "\n");
}

}  // namespace

std::string StepReport::toJson() const {
    return nlohmann::json{
        {"step", step},           {"failed", failed},         {"fromDisk", fromDisk},
        {"particles", particles}, {"voxels", voxels},         {"bytes", bytes},
        {"read", readSeconds},    {"bake", bakeSeconds},      {"write", writeSeconds},
        {"load", loadSeconds},    {"maxDensity", maxDensity}, {"seconds", seconds},
        {"from", from},           {"device", device},         {"error", error},
        {"warnings", warnings},   {"bounded", bounded}}
        .dump();
}

StepReport StepReport::fromJson(const std::string& text) {
    try {
        const nlohmann::json j = nlohmann::json::parse(text);
        StepReport r;
        r.step = j.at("step"), r.failed = j.at("failed"), r.fromDisk = j.at("fromDisk");
        r.particles = j.at("particles"), r.voxels = j.at("voxels"), r.bytes = j.at("bytes");
        r.readSeconds = j.at("read"), r.bakeSeconds = j.at("bake"), r.writeSeconds = j.at("write");
        r.loadSeconds = j.at("load"), r.maxDensity = j.at("maxDensity"),
        r.seconds = j.at("seconds");
        r.from = j.at("from"), r.device = j.at("device"), r.error = j.at("error");
        r.warnings = j.at("warnings").get<std::vector<std::string>>();
        r.bounded = j.at("bounded");
        return r;
    } catch (const nlohmann::json::exception& e) {
        throw plume::Error(std::string("a step report between ranks is malformed: ") + e.what());
    }
}

namespace {

/// "streamed within --memory: 3 slabs along x (4 passes over the step), the largest 41.2 M
/// particles with its halo, est. 1.9 GiB of the 2.0 GiB a slab may take".
std::string boundedLine(const cache::TiledBakeStats& s) {
    char buf[256];
    std::snprintf(
        buf, sizeof buf,
        "streamed within --memory: %zu slab%s along %c (%zu passes over the step%s), "
        "the largest %.3g M particles with its halo, est. %s of the %s a slab may take",
        s.tiles, s.tiles == 1 ? "" : "s", "xyz"[s.axis], s.passes,
        s.ranks > 0
            ? (" on " + std::to_string(s.ranks) + (s.ranks == 1 ? " rank" : " ranks")).c_str()
            : "",
        double(s.largestTile) * 1e-6, formatBytes(s.estimatedPeakBytes).c_str(),
        formatBytes(s.tileBytes).c_str());
    return buf;
}

}  // namespace

StepReport bakeStep(cache::StepBaker& baker, std::size_t i, bool catchAll) {
    return reportStep(i, catchAll, [&] { return std::optional(baker.get(i)); });
}

StepReport reportStep(std::size_t i, bool catchAll,
                      const std::function<std::optional<cache::StepOutcome>()>& produce) {
    const auto t0 = std::chrono::steady_clock::now();
    StepReport r;
    r.step = i;
    auto fail = [&](const char* what) { r.failed = true, r.error = what; };
    try {
        const std::optional<cache::StepOutcome> made = produce();
        if (!made) {
            r.seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            return r;
        }
        const cache::StepOutcome& o = *made;
        r.warnings = o.warnings;
        r.fromDisk = o.fromDisk;
        r.device = o.fromDisk ? "" : o.device;
        r.particles = o.particles;
        r.voxels = o.step.activeVoxels();
        r.bytes = o.bytesWritten;
        r.readSeconds = o.readSeconds, r.bakeSeconds = o.bakeSeconds;
        r.writeSeconds = o.writeSeconds, r.loadSeconds = o.loadSeconds;
        r.maxDensity = o.step.meta.maxDensity;
        r.from = o.fromDisk ? "cache" : kernels::backendName(o.backend);
        if (o.bounded) r.bounded = boundedLine(*o.bounded);
    } catch (const plume::Error& e) {
        fail(e.what());
    } catch (const std::bad_alloc&) {
        if (!catchAll) throw;
        fail("out of memory (--memory or --max-read bound a rank's step)");
    } catch (const std::exception& e) {
        if (!catchAll) throw;
        fail((std::string("internal error: ") + e.what()).c_str());
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

void BakeTally::addJson(const std::string& text, int rank) {
    StepReport r;
    try {
        r = StepReport::fromJson(text);
    } catch (const plume::Error& e) {
        r.failed = true, r.error = e.what();
    }
    add(r, rank);
    std::fflush(stdout);
}

BakeTally::BakeTally(std::size_t total, bool stats, bool bar, bool ranks)
    : mTotal(total), mStats(stats), mBar(bar), mRanks(ranks) {}

void BakeTally::printStatsHeader() const {
    if (!mStats) return;
    std::printf("%6s %10s %8s %8s %8s %8s %12s %12s %10s  %s%s\n", "step", "particles", "read s",
                "bake s", "write s", "load s", "active vox", "max rho", "bytes", "from",
                mRanks ? "   rank" : "");
}

void BakeTally::add(const StepReport& o, int rank) {
    const char* nl = mBar ? "\n" : "";
    for (const std::string& w : o.warnings) std::fprintf(stderr, "%swarning: %s\n", nl, w.c_str());
    if (o.failed) {
        ++failed;
        if (rank >= 0)
            std::fprintf(stderr, "%splume bake: rank %d: step %zu: %s\n", nl, rank, o.step,
                         o.error.c_str());
        else
            std::fprintf(stderr, "%splume bake: step %zu: %s\n", nl, o.step, o.error.c_str());
    } else {
        if (o.fromDisk)
            ++fromDisk;
        else
            device = o.device;
        particles += o.particles;
        voxels += o.voxels;
        bytes += o.bytes;
        bakeSeconds += o.bakeSeconds;
        seenMax = std::max(seenMax, o.maxDensity);
        if (mStats) {
            std::printf("%6zu %10zu %8.3f %8.3f %8.3f %8.3f %12zu %12.6g %10zu  %s", o.step,
                        o.particles, o.readSeconds, o.bakeSeconds, o.writeSeconds, o.loadSeconds,
                        o.voxels, o.maxDensity, o.bytes, o.from.c_str());
            if (rank >= 0)
                std::printf("%*s%d", int(std::max<std::size_t>(1, 8 - o.from.size())), "", rank);
            std::printf("\n");
            if (!o.bounded.empty()) std::printf("%6s %s\n", "", o.bounded.c_str());
        }
    }
    ++done;
    workSeconds += o.seconds;
    if (mBar) {
        // Across ranks the steps overlap: the rate is over the wall clock, not the sum of steps.
        const double clock =
            mRanks
                ? std::chrono::duration<double>(std::chrono::steady_clock::now() - mStart).count()
                : workSeconds;
        const double perStep = clock / double(done);
        progressBar(done, mTotal, double(particles) / std::max(clock, 1e-9),
                    perStep * double(mTotal - done));
    }
}

void BakeTally::printSummary(double total, const cache::Workspace& ws, bool writesFailed) const {
    const std::size_t baked = done - fromDisk - failed;
    std::printf(
        "baked %zu steps, %zu from the cache, %zu failed, in %.2f s (%.3f s per step; bake "
        "%.3f s per baked step, %sparticles/s)\n",
        baked, fromDisk, failed, total, total / double(std::max<std::size_t>(done, 1)),
        bakeSeconds / double(std::max<std::size_t>(baked, 1)),
        humanCount(baked ? double(particles) / std::max(bakeSeconds, 1e-9) : 0.0).c_str());
    if (!device.empty()) std::printf("  device   %s\n", device.c_str());
    std::printf(
        "  voxels   %s active per step (mean); %s written\n",
        humanCount(double(voxels) / double(std::max<std::size_t>(done - failed, 1))).c_str(),
        plume::formatBytes(double(bytes)).c_str());
    const cache::BakeIndex idx = ws.index();
    if (writesFailed)
        std::printf("  max rho  %.6g over the %zu steps baked in memory (not kept)\n", seenMax,
                    done - failed);
    else if (const auto all = idx.allStepsMax())
        std::printf("  max rho  %.6g over all %zu steps (the normalisation reference)\n", *all,
                    idx.stepCount);
    else
        std::printf("  max rho  %.6g over the %zu of %zu steps baked so far\n", idx.seenMax(),
                    idx.maxDensity.size(), ws.dataset().stepCount());
}

}  // namespace plume::cli
