// dist::start of the `screen` program (launch.hpp): never MPI in this process.
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>

#include "engine/diag/diagnostic.hpp"
#include "engine/dist/launch.hpp"

namespace mountscreen::dist {

std::unique_ptr<Reducer> start(int& /*argc*/, char**& argv) {
  const std::optional<int> ranks = launcher_size();
  if (!ranks) return std::make_unique<LocalReducer>();
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::string mpi = (self.parent_path() / (self.filename().string() + "-mpi")).string();
    if (::access(mpi.c_str(), X_OK) == 0) {
      ::execv(mpi.c_str(), argv);  // returns only on failure
    }
  }
  if (*ranks == 1) return std::make_unique<LocalReducer>();
  Diagnostic d;
  d.code = "mpi-not-built";
  d.message =
      fmt::format("started as one of {} ranks, but this program was built without MPI", *ranks);
  d.hint =
      "install Open MPI (scripts/install-deps.sh: libopenmpi-dev) and build again, so that "
      "screen-mpi is built beside screen; or run the command without mpirun";
  throw InputError(std::move(d));
}

}  // namespace mountscreen::dist
