// How a process of the `screen` program starts: alone, or as one rank of P that a
// launcher (mpirun, srun) started.
//
// Two programs are built from the same sources. `screen` links no MPI library (the
// release build links it statically, and Debian's Open MPI has no static archives);
// `screen-mpi`, built where find_package(MPI) succeeds, links Open MPI dynamically.
// When `screen` finds itself started by a launcher it replaces itself (execv) with
// `screen-mpi` from its own directory, with the same arguments and environment, so
// `mpirun -n P screen ...` is all a user types, and `screen` run alone never loads MPI.
#pragma once

#include <memory>
#include <optional>

#include "engine/dist/reducer.hpp"

namespace mountscreen::dist {

// The number of ranks a launcher says this process is one of: the environment's
// OMPI_COMM_WORLD_SIZE (mpirun of Open MPI), PMI_SIZE (srun --mpi=pmi2, other PMI
// launchers) or, with PMIX_RANK, SLURM_STEP_NUM_TASKS (srun --mpi=pmix); nullopt when
// none is set (started alone). Throws InputError srun-without-mpi when srun started
// this process as one of several tasks of a step without an MPI plugin
// (SLURM_STEP_NUM_TASKS > 1 and none of the above): the tasks could not work together.
std::optional<int> launcher_size();

// The Reducer of this process, for main() to own for the whole run. In `screen`
// (launch_local.cpp): a LocalReducer when started alone; under a launcher it execs
// `screen-mpi` (returning only when there is none: then a LocalReducer for one
// rank, and InputError mpi-not-built for several). In `screen-mpi` (mpi_reducer.cpp):
// MPI_Init_thread and an MpiReducer under a launcher, a LocalReducer alone.
std::unique_ptr<Reducer> start(int& argc, char**& argv);

}  // namespace mountscreen::dist
