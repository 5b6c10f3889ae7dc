// SPDX-License-Identifier: MIT
// The ranks of an MPI job, as the cluster bake needs them, behind a face with no MPI type in it:
// MPI is included by MpiJob.cpp alone (the build without MPI compiles MpiJobOff.cpp instead),
// and nothing below tools/ knows about it. Results travel as opaque byte strings; what they
// mean is the bake's business (ClusterBake.cpp).
#pragma once
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace plume::cli {

/// What the environment says about a launcher (mpirun, srun, mpiexec), read without any MPI call.
struct Launcher {
    bool launched = false;  ///< OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK is set
    int size = 1;           ///< processes in the job (1 when the launcher does not say)
    int rank = 0;           ///< this process's rank (OMPI_COMM_WORLD_RANK, PMI_RANK, PMIX_RANK)
    std::string variable;   ///< the variable that said so
};
Launcher launcherFromEnvironment();

/// Whether this plume was built with MPI (CMake option PLUME_MPI).
bool mpiBuilt() noexcept;

class MpiJob {
  public:
    /// MPI_Init_thread (serialized: rank 0 serves the work queue from a second thread).
    /// Throws plume::Error when MPI is not built in or cannot start.
    static std::unique_ptr<MpiJob> start();
    virtual ~MpiJob() = default;  ///< MPI_Finalize

    virtual int rank() const = 0;
    virtual int size() const = 0;
    /// Ranks on this rank's node (MPI_Comm_split_type SHARED) and distinct nodes in the job.
    virtual int nodeRanks() const = 0;
    virtual int nodes() const = 0;
    /// Whether rank 0 bakes too (it does when MPI gives the threads it needs to serve meanwhile).
    virtual bool rootWorks() const = 0;

    /// Collectives over every rank. Waiting ranks sleep rather than spin: on a node the ranks
    /// share, a spinning rank would take the cores a baking one needs.
    virtual void barrier() = 0;
    /// Rank 0's `text` on every rank.
    virtual std::string broadcast(const std::string& text) = 0;
    /// Every rank's `text`, on rank 0 (empty elsewhere), in rank order.
    virtual std::vector<std::string> gather(const std::string& text) = 0;
    /// The largest `value` over the ranks, on every rank.
    virtual int maxOver(int value) = 0;

    /// Runs `work(item)` for every item of `items` across the ranks: each rank takes the next
    /// item from rank 0's queue when it is done with its last one, so a slow item never idles
    /// the others. On rank 0, `report(rank, result)` gets every result as it arrives (from the
    /// one thread that serves the queue, or rank 0's own). `work` must not throw. Returns,
    /// on rank 0, each rank's busy seconds (time inside `work`); elsewhere empty.
    using Work = std::function<std::string(std::size_t item)>;
    using Report = std::function<void(int rank, const std::string& result)>;
    virtual std::vector<double> distribute(const std::vector<std::size_t>& items, const Work& work,
                                           const Report& report) = 0;
};

}  // namespace plume::cli
