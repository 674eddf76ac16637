#include <cstdlib>
#include <stdexcept>
#include <string>

#include "engine/dist/launch.hpp"

namespace mountscreen::dist {

std::optional<int> launcher_size() {
  // A PMIx launcher other than Open MPI's (srun --mpi=pmix) says the size only in its
  // own words; SLURM_STEP_NUM_TASKS is set for a job step's tasks, not for the batch
  // script around them.
  const bool pmix = std::getenv("PMIX_RANK") != nullptr;
  for (const char* name :
       {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", pmix ? "SLURM_STEP_NUM_TASKS" : ""}) {
    if (*name == '\0') continue;
    if (const char* v = std::getenv(name); v != nullptr && *v != '\0') {
      try {
        const int n = std::stoi(v);
        if (n >= 1) return n;
      } catch (const std::exception&) {
      }
    }
  }
  return std::nullopt;
}

}  // namespace mountscreen::dist
