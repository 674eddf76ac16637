#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <optional>
#include <string>

#include "engine/diag/diagnostic.hpp"
#include "engine/dist/launch.hpp"

namespace mountscreen::dist {
namespace {

using Vars = std::map<std::string, std::string>;

// The launchers' variables as one test sets them; the process's own are put back after.
class LauncherEnv {
 public:
  explicit LauncherEnv(const Vars& set = {}) {
    for (const char* name : kNames) {
      if (const char* v = std::getenv(name)) saved_[name] = v;
      ::unsetenv(name);
    }
    for (const auto& [name, value] : set) ::setenv(name.c_str(), value.c_str(), 1);
  }
  ~LauncherEnv() {
    for (const char* name : kNames) ::unsetenv(name);
    for (const auto& [name, value] : saved_) ::setenv(name.c_str(), value.c_str(), 1);
  }
  LauncherEnv(const LauncherEnv&) = delete;
  LauncherEnv& operator=(const LauncherEnv&) = delete;

 private:
  static constexpr const char* kNames[] = {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK",
                                           "SLURM_STEP_NUM_TASKS"};
  std::map<std::string, std::string> saved_;
};

TEST(LauncherSize, AloneWithoutALaunchersVariables) {
  const LauncherEnv env;
  EXPECT_EQ(launcher_size(), std::nullopt);
}

TEST(LauncherSize, ReadsEachLaunchersWords) {
  {
    const LauncherEnv env(Vars{{"OMPI_COMM_WORLD_SIZE", "3"}});  // mpirun
    EXPECT_EQ(launcher_size(), 3);
  }
  {
    const LauncherEnv env(
        Vars{{"PMI_SIZE", "2"}, {"SLURM_STEP_NUM_TASKS", "2"}});  // srun --mpi=pmi2
    EXPECT_EQ(launcher_size(), 2);
  }
  {
    // srun --mpi=pmix: PMIx names the rank, Slurm the size.
    const LauncherEnv env(Vars{{"PMIX_RANK", "0"}, {"SLURM_STEP_NUM_TASKS", "4"}});
    EXPECT_EQ(launcher_size(), 4);
  }
  {
    // mpirun inside a Slurm allocation: Open MPI's count wins.
    const LauncherEnv env(Vars{{"OMPI_COMM_WORLD_SIZE", "2"}, {"SLURM_STEP_NUM_TASKS", "1"}});
    EXPECT_EQ(launcher_size(), 2);
  }
}

TEST(LauncherSize, OneTaskOfSrunWithoutMpiRunsAlone) {
  const LauncherEnv env(Vars{{"SLURM_STEP_NUM_TASKS", "1"}});
  EXPECT_EQ(launcher_size(), std::nullopt);
}

TEST(LauncherSize, SeveralTasksOfSrunWithoutMpiAreAnError) {
  const LauncherEnv env(Vars{{"SLURM_STEP_NUM_TASKS", "2"}});
  try {
    (void)launcher_size();
    FAIL() << "no error";
  } catch (const InputError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1U);
    EXPECT_EQ(e.diagnostics().items()[0].code, "srun-without-mpi");
    EXPECT_NE(e.diagnostics().items()[0].hint.find("--mpi=pmix"), std::string::npos);
  }
}

}  // namespace
}  // namespace mountscreen::dist
