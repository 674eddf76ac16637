#include <fmt/format.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "engine/diag/diagnostic.hpp"
#include "engine/dist/launch.hpp"

namespace mountscreen::dist {

namespace {

std::optional<int> positive(const char* name) {
  if (const char* v = std::getenv(name); v != nullptr && *v != '\0') {
    try {
      const int n = std::stoi(v);
      if (n >= 1) return n;
    } catch (const std::exception&) {
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<int> launcher_size() {
  // A PMIx launcher other than Open MPI's (srun --mpi=pmix) says the size only in its
  // own words; SLURM_STEP_NUM_TASKS is set for a job step's tasks, not for the batch
  // script around them.
  const bool pmix = std::getenv("PMIX_RANK") != nullptr;
  for (const char* name :
       {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", pmix ? "SLURM_STEP_NUM_TASKS" : ""}) {
    if (*name == '\0') continue;
    if (const std::optional<int> n = positive(name)) return n;
  }
  // srun without an MPI plugin (--mpi=none, Slurm's usual MpiDefault) starts the tasks
  // with no way to reach each other: each would run the whole command alone, all of
  // them writing the same outputs.
  if (const std::optional<int> tasks = positive("SLURM_STEP_NUM_TASKS"); tasks && *tasks > 1) {
    Diagnostic d;
    d.code = "srun-without-mpi";
    d.message = fmt::format(
        "started by srun as one of {} tasks without an MPI plugin: each task would run the "
        "whole command alone",
        *tasks);
    d.hint =
        "run `srun --mpi=pmix ...` (or set MpiDefault=pmix in slurm.conf); to run separate "
        "commands as the tasks of one step on purpose, start each as "
        "`env -u SLURM_STEP_NUM_TASKS screen ...`";
    throw InputError(std::move(d));
  }
  return std::nullopt;
}

}  // namespace mountscreen::dist
