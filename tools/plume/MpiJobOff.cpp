// SPDX-License-Identifier: MIT
// MpiJob in a build without MPI (-DPLUME_MPI=OFF, or no MPI found): the bake says how to get
// the MPI build when a launcher starts it (ClusterBake.cpp); nothing here can start a job.
#include "MpiJob.h"
#include "plume/Error.h"

namespace plume::cli {

bool mpiBuilt() noexcept {
    return false;
}

std::unique_ptr<MpiJob> MpiJob::start() {
    throw plume::Error("this plume was built without MPI");
}

}  // namespace plume::cli
