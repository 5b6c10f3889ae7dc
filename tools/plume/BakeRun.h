// SPDX-License-Identifier: MIT
// What `plume bake` does per step and says about it, shared by the single-process bake
// (BakeCommand.cpp) and the bake across MPI ranks (ClusterBake.cpp): a step's report (which
// travels between ranks as JSON), the running tally with its progress bar and --stats lines,
// and the summary.
#pragma once
#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "BakeFlags.h"
#include "Commands.h"
#include "plume/cache/StepBaker.h"
#include "plume/cache/Workspace.h"

namespace plume::cli {

/// The command line of `plume bake`.
struct BakeArgs {
    std::string file, demo, steps, memory;
    bool gradient = false, stats = false, force = false, quiet = false;
    int threads = 0;  ///< TBB threads (per rank under MPI); 0: the default
    DatasetFlags dataset;
    BakeFlags bake;

    /// What every step is made of: the density in the --volume-format's form, and the gradient
    /// on request (vdb form only: BakeFlags::checkGradient refuses it with bricks).
    cache::ProductRequest products() const {
        return {.gradient = gradient, .bricks = bake.bricks()};
    }
};

/// One step of a bake, as the rank that baked it saw it.
struct StepReport {
    std::size_t step = 0;
    bool failed = false, fromDisk = false;
    std::size_t particles = 0, voxels = 0, bytes = 0;
    double readSeconds = 0, bakeSeconds = 0, writeSeconds = 0, loadSeconds = 0, maxDensity = 0;
    double seconds = 0;  ///< the whole step, wall clock
    std::string from, device,
        error;            ///< "cache" or the backend; the device when baked; why it failed
    std::string bounded;  ///< a bake within --memory: its slabs and passes (--stats), or ""
    std::vector<std::string> warnings;

    std::string toJson() const;
    /// Throws plume::Error for a message that is not a report.
    static StepReport fromJson(const std::string& text);
};

/// Bakes (or loads) step `i`. A plume::Error becomes a failed report; with `catchAll` every
/// exception does (under MPI one rank must not take the job down with it).
StepReport bakeStep(cache::StepBaker& baker, std::size_t i, bool catchAll);
/// The report of step `i` from `produce` (its outcome), errors caught as bakeStep does them;
/// `produce` returning nothing leaves the report empty but for its step and time.
StepReport reportStep(std::size_t i, bool catchAll,
                      const std::function<std::optional<cache::StepOutcome>()>& produce);

/// Adds up the reports of a bake and prints as they come: warnings, the --stats line or the
/// error (naming the rank under MPI), and the progress bar on a terminal.
class BakeTally {
  public:
    BakeTally(std::size_t total, bool stats, bool bar, bool ranks);
    void printStatsHeader() const;
    /// `rank` < 0: a single process (its lines name no rank).
    void add(const StepReport& report, int rank = -1);
    /// A report as it travels between ranks (StepReport::toJson); a malformed one is a failure.
    void addJson(const std::string& report, int rank);

    std::size_t done = 0, fromDisk = 0, failed = 0, particles = 0, voxels = 0, bytes = 0;
    double bakeSeconds = 0, workSeconds = 0, seenMax = 0;
    std::string device;

    /// The summary lines (steps, times, device, voxels, the normalisation reference).
    void printSummary(double totalSeconds, const cache::Workspace& ws, bool writesFailed) const;

  private:
    std::size_t mTotal;
    bool mStats, mBar, mRanks;
    std::chrono::steady_clock::time_point mStart = std::chrono::steady_clock::now();
};

/// "1.23 M": the figures of the progress bar and the summary.
std::string humanCount(double v);

/// The bake across the ranks of an MPI job (ClusterBake.cpp); returns the exit status, the same
/// on every rank.
int bakeAcrossRanks(const BakeArgs& args);

}  // namespace plume::cli
