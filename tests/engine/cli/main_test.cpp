// The program's entry: main() builds only the subcommand named on the command line,
// so every subcommand must still be reachable by name, listed by --help, and the
// short form `screen RULES DATA` must still mean `screen run RULES DATA`.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/run.hpp"

namespace mountscreen::fixtures {
namespace {

const char* const kSubcommands[] = {"analyze",  "run",    "compare", "tune",   "check",
                                    "generate", "schema", "inspect", "convert"};

TEST(Main, HelpListsEverySubcommand) {
  const RunResult r = run_screen({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* name : kSubcommands) {
    EXPECT_NE(r.out.find(std::string("\n  ") + name + " "), std::string::npos) << name;
  }
}

TEST(Main, EverySubcommandIsBuiltWhenNamed) {
  for (const char* name : kSubcommands) {
    const RunResult r = run_screen({std::string(name), "--help"});
    EXPECT_EQ(r.exit_code, 0) << name;
    EXPECT_NE(r.out.find(std::string("Usage: ") + name + " "), std::string::npos)
        << name << ": " << r.out;
  }
}

TEST(Main, AnythingElseFirstIsTheRunSubcommand) {
  // `run` needs its two positionals: the short form reports run's own usage error.
  const RunResult r = run_screen({"rules.req"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("data is required"), std::string::npos) << r.err;
  // Options before the positionals are run's options too.
  const RunResult options_first = run_screen({"--threads", "1", "rules.req"});
  EXPECT_EQ(options_first.exit_code, 2);
  EXPECT_NE(options_first.err.find("data is required"), std::string::npos) << options_first.err;
  const RunResult none = run_screen({});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("A subcommand is required"), std::string::npos) << none.err;
}

TEST(Main, MisspeltCommandsAreNamedWithTheClosestOne) {
  for (const auto& [typed, meant] : {std::pair{"analyse x.toml", "analyze"},
                                     std::pair{"generat datasets/nominal.toml", "generate"},
                                     std::pair{"comapre a.req b.req d.parquet", "compare"},
                                     std::pair{"inspcet", "inspect"}}) {
    // The typed words, split at spaces as a shell would.
    std::vector<std::string> words;
    std::istringstream in(typed);
    for (std::string w; in >> w;) words.push_back(w);
    const RunResult r = run_screen(words);
    EXPECT_EQ(r.exit_code, 2) << typed;
    const std::string word = std::string(typed).substr(0, std::string(typed).find(' '));
    EXPECT_NE(r.err.find("error[unknown-command]: unknown command '" + word + "'; did you mean '" +
                         meant + "'?"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("parquet"), std::string::npos) << r.err;
  }
  // Nothing close: no suggestion, the list of commands.
  const RunResult far = run_screen({"frobnicate"});
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_NE(far.err.find("unknown command 'frobnicate'\n"), std::string::npos) << far.err;
  EXPECT_NE(far.err.find("analyze, run, compare"), std::string::npos) << far.err;
  // A bare word that is an existing file is a rule file, as before.
  const fixtures::TempDir tmp("main-rules");
  const std::filesystem::path& dir = tmp.path();
  const std::string cwd = std::filesystem::current_path().string();
  std::filesystem::current_path(dir);
  write_text(dir.string(), "myrules", "require a: VDV < 1\n");
  const RunResult file = run_screen({"myrules"});
  std::filesystem::current_path(cwd);
  EXPECT_EQ(file.exit_code, 2);
  EXPECT_NE(file.err.find("data is required"), std::string::npos) << file.err;
}

TEST(Main, HelpPrintsTheHelp) {
  const RunResult all = run_screen({"help"});
  EXPECT_EQ(all.exit_code, 0) << all.err;
  for (const char* name : kSubcommands) {
    EXPECT_NE(all.out.find(std::string("\n  ") + name + " "), std::string::npos) << name;
  }
  const RunResult one = run_screen({"help", "analyze"});
  EXPECT_EQ(one.exit_code, 0) << one.err;
  EXPECT_NE(one.out.find("Usage: analyze "), std::string::npos) << one.out;
  const RunResult typo = run_screen({"help", "analyse"});
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("did you mean 'analyze'?"), std::string::npos) << typo.err;
}

}  // namespace
}  // namespace mountscreen::fixtures
