// The program's entry: main() builds only the subcommand named on the command line,
// so every subcommand must still be reachable by name, listed by --help, and the
// short form `screen RULES DATA` must still mean `screen run RULES DATA`.
#include <gtest/gtest.h>

#include "tests/support/run.hpp"

namespace mountscreen::fixtures {
namespace {

const char* const kSubcommands[] = {"analyze",  "run",    "compare", "tune",   "check",
                                    "generate", "schema", "inspect", "convert"};

TEST(Main, HelpListsEverySubcommand) {
  const RunResult r = run_screen("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* name : kSubcommands) {
    EXPECT_NE(r.out.find(std::string("\n  ") + name + " "), std::string::npos) << name;
  }
}

TEST(Main, EverySubcommandIsBuiltWhenNamed) {
  for (const char* name : kSubcommands) {
    const RunResult r = run_screen(std::string(name) + " --help");
    EXPECT_EQ(r.exit_code, 0) << name;
    EXPECT_NE(r.out.find(std::string("Usage: ") + name + " "), std::string::npos)
        << name << ": " << r.out;
  }
}

TEST(Main, AnythingElseFirstIsTheRunSubcommand) {
  // `run` needs its two positionals: the short form reports run's own usage error.
  const RunResult r = run_screen("rules.req");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("data is required"), std::string::npos) << r.err;
  const RunResult none = run_screen("");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("A subcommand is required"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace mountscreen::fixtures
