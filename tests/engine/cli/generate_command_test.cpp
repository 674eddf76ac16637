#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "tests/support/run.hpp"

namespace mountscreen {
namespace {

namespace fs = std::filesystem;
const std::string kNominal = std::string(MOUNTSCREEN_SOURCE_DIR) + "/datasets/nominal.toml";

TEST(GenerateCommand, WritesTheDatasetAndASummary) {
  const fixtures::TempDir tmp("gen-cli");
  const std::filesystem::path& dir = tmp.path();
  const std::string out = (dir / "d.parquet").string();
  const auto r = fixtures::run_screen(
      {"generate", kNominal, "-n", "300", "--seed", "5", "--threads", "2", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("300 rows"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ok"), std::string::npos);
  EXPECT_NE(r.out.find("setups/s"), std::string::npos);
  EXPECT_TRUE(r.err.empty()) << "no progress bar when stderr is not a terminal: " << r.err;
  EXPECT_TRUE(fs::exists(out));
  // The same rows again with one thread, byte for byte.
  const std::string out1 = (dir / "d1.parquet").string();
  ASSERT_EQ(fixtures::run_screen({"generate", kNominal, "-n", "300", "--seed", "5", "--threads",
                                  "1", "-q", "-o", out1})
                .exit_code,
            0);
  EXPECT_EQ(fixtures::read_file(out), fixtures::read_file(out1));
  // inspect shows the provenance.
  const auto i = fixtures::run_screen({"inspect", out});
  EXPECT_EQ(i.exit_code, 0);
  EXPECT_NE(i.out.find("mountscreen.seed"), std::string::npos) << i.out;
}

TEST(GenerateCommand, BadOptionsAreExitTwo) {
  EXPECT_EQ(fixtures::run_screen({"generate", kNominal, "--rows", "5", "-o", "/tmp/never.parquet"})
                .exit_code,
            2);
  EXPECT_EQ(fixtures::run_screen(
                {"generate", kNominal, "-n", "10", "--rows", "5:50", "-o", "/tmp/never.parquet"})
                .exit_code,
            2);
  EXPECT_EQ(fixtures::run_screen({"generate", kNominal, "--method", "halton"}).exit_code, 2);
  EXPECT_FALSE(fs::exists("/tmp/never.parquet"));
}

TEST(GenerateCommand, SobolWarnsWhenNIsNotAPowerOfTwo) {
  const fixtures::TempDir tmp("gen-sobol");
  const std::filesystem::path& dir = tmp.path();
  const auto r = fixtures::run_screen(
      {"generate", kNominal, "-n", "100", "--method", "sobol", "-o", (dir / "s.parquet").string()});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find("power of two"), std::string::npos) << r.err;
}

// What a batch scheduler or a shell sends to end a run (SIGINT, Ctrl-C, acts the same):
// the run ends by that signal and leaves no temporary behind.
class GenerateSignal : public ::testing::TestWithParam<std::pair<const char*, int>> {};

TEST_P(GenerateSignal, LeavesNoPartialFile) {
  const auto [name, number] = GetParam();
  const fixtures::TempDir tmp(std::string("gen-sig") + name);
  const std::filesystem::path& dir = tmp.path();
  const std::string out = (dir / "big.parquet").string();
  // A design far too large to finish; signal it once it is under way.
  const pid_t pid = fixtures::spawn_program(
      MOUNTSCREEN_SCREEN_EXE, {"generate", kNominal, "-n", "50000000", "-q", "-o", out},
      (dir / "stdout").string(), (dir / "stderr").string());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(::kill(pid, number), 0);
  // Ended by signal N, reported as 128 + N (as a shell reports it).
  EXPECT_EQ(fixtures::wait_exit_code(pid, std::chrono::seconds(60)), 128 + number)
      << fixtures::read_file(dir / "stderr");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) {
    const auto file = e.path().filename().string();
    if (file != "stdout" && file != "stderr") left.push_back(file);
  }
  EXPECT_TRUE(left.empty()) << "left behind: " << (left.empty() ? "" : left.front());
}

INSTANTIATE_TEST_SUITE_P(TermAndHup, GenerateSignal,
                         ::testing::Values(std::pair{"TERM", SIGTERM}, std::pair{"HUP", SIGHUP}),
                         [](const auto& p) { return std::string(p.param.first); });

// A run killed outright (-9) leaves its temporaries; the next write of the same target
// removes them. For CSV the run's Parquet intermediate (and its own temporary) too.
class GenerateKilled : public ::testing::TestWithParam<const char*> {};

TEST_P(GenerateKilled, ItsTemporariesAreRemovedByTheNextWrite) {
  const std::string name = GetParam();
  const fixtures::TempDir tmp("gen-kill9");
  const std::filesystem::path& dir = tmp.path();
  const fixtures::TempDir logs("gen-kill9-logs");  // the killed run's stdout and stderr
  const std::string out = (dir / name).string();
  const pid_t pid = fixtures::spawn_program(
      MOUNTSCREEN_SCREEN_EXE, {"generate", kNominal, "-n", "50000000", "-q", "-o", out},
      logs.file("stdout"), logs.file("stderr"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  EXPECT_EQ(fixtures::wait_exit_code(pid, std::chrono::seconds(60)), 128 + SIGKILL);
  std::size_t temporaries = 0;
  for (const auto& e : fs::directory_iterator(dir))
    temporaries += e.path().filename().string().rfind(name + ".tmp-", 0) == 0;
  ASSERT_GE(temporaries, 1U) << "the premise: kill -9 leaves the temporary";
  const auto r = fixtures::run_screen({"generate", kNominal, "-n", "200", "-q", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{name}));
}

INSTANTIATE_TEST_SUITE_P(ParquetAndCsv, GenerateKilled, ::testing::Values("big.parquet", "big.csv"),
                         [](const auto& p) { return std::string(p.param).substr(4); });

TEST(GenerateCommand, TheOutputFormatFollowsTheExtension) {
  const fixtures::TempDir tmp("gen-csv");
  const std::filesystem::path& dir = tmp.path();
  const std::string pq = (dir / "d.parquet").string(), csv = (dir / "d.csv").string();
  ASSERT_EQ(fixtures::run_screen({"generate", kNominal, "-n", "40", "-q", "-o", pq}).exit_code, 0);
  const auto r =
      fixtures::run_screen({"generate", kNominal, "-n", "40", "--threads", "1", "-o", csv});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("; 1 thread)"), std::string::npos) << r.out;
  // The CSV holds what the Parquet file holds: `screen convert` of the Parquet file to
  // CSV (a path checked against DuckDB in tests/interop) gives the same bytes.
  const std::string converted = (dir / "c.csv").string();
  ASSERT_EQ(fixtures::run_screen({"convert", pq, converted}).exit_code, 0);
  const std::string text = fixtures::read_file(csv);
  EXPECT_EQ(text, fixtures::read_file(converted));
  EXPECT_EQ(text.rfind("id,engine_kx,", 0), 0u) << text.substr(0, 40);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 41);
  // Neither .parquet nor .csv: exit 2 before any work, nothing written.
  const auto bad = fixtures::run_screen(
      {"generate", kNominal, "-n", "40", "-q", "-o", (dir / "d.txt").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("error[unknown-output-format]"), std::string::npos) << bad.err;
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 3u);  // d.parquet, d.csv, c.csv: no temporary left over
}

}  // namespace
}  // namespace mountscreen
