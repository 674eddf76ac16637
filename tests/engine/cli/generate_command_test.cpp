#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/run.hpp"

namespace mountscreen {
namespace {

namespace fs = std::filesystem;
const std::string kNominal = std::string(MOUNTSCREEN_SOURCE_DIR) + "/datasets/nominal.toml";

TEST(GenerateCommand, WritesTheDatasetAndASummary) {
  const auto dir = fixtures::temp_dir("gen-cli");
  const std::string out = (dir / "d.parquet").string();
  const auto r = fixtures::run_screen("generate '" + kNominal + "' -n 300 --seed 5 --threads 2 -o '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("300 rows"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ok"), std::string::npos);
  EXPECT_NE(r.out.find("setups/s"), std::string::npos);
  EXPECT_TRUE(r.err.empty()) << "no progress bar when stderr is not a terminal: " << r.err;
  EXPECT_TRUE(fs::exists(out));
  // The same rows again with one thread, byte for byte.
  const std::string out1 = (dir / "d1.parquet").string();
  ASSERT_EQ(fixtures::run_screen("generate '" + kNominal + "' -n 300 --seed 5 --threads 1 -q -o '" + out1 + "'").exit_code, 0);
  EXPECT_EQ(fixtures::read_file(out), fixtures::read_file(out1));
  // inspect shows the provenance.
  const auto i = fixtures::run_screen("inspect '" + out + "'");
  EXPECT_EQ(i.exit_code, 0);
  EXPECT_NE(i.out.find("mountscreen.seed"), std::string::npos) << i.out;
  fs::remove_all(dir);
}

TEST(GenerateCommand, BadOptionsAreExitTwo) {
  EXPECT_EQ(fixtures::run_screen("generate '" + kNominal + "' --rows 5 -o /tmp/never.parquet").exit_code, 2);
  EXPECT_EQ(fixtures::run_screen("generate '" + kNominal + "' -n 10 --rows 5:50 -o /tmp/never.parquet").exit_code, 2);
  EXPECT_EQ(fixtures::run_screen("generate '" + kNominal + "' --method halton").exit_code, 2);
  EXPECT_FALSE(fs::exists("/tmp/never.parquet"));
}

TEST(GenerateCommand, SobolWarnsWhenNIsNotAPowerOfTwo) {
  const auto dir = fixtures::temp_dir("gen-sobol");
  const auto r = fixtures::run_screen("generate '" + kNominal + "' -n 100 --method sobol -o '" + (dir / "s.parquet").string() + "'");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find("power of two"), std::string::npos) << r.err;
  fs::remove_all(dir);
}


// What a batch scheduler or a shell sends to end a run (SIGINT, Ctrl-C, acts the same,
// but a background job of a script starts with it ignored): the run ends by that
// signal and leaves no temporary behind.
class GenerateSignal : public ::testing::TestWithParam<std::pair<const char*, int>> {};

TEST_P(GenerateSignal, LeavesNoPartialFile) {
  const auto [name, number] = GetParam();
  const auto dir = fixtures::temp_dir(std::string("gen-sig") + name);
  const std::string out = (dir / "big.parquet").string();
  // A design far too large to finish; signal it once it is under way. The script
  // is a file, so that no quoting layer expands its $ variables early.
  const std::string script = (dir / "interrupt.sh").string();
  std::ofstream(script) << "'" << MOUNTSCREEN_SCREEN_EXE << "' generate '" << kNominal
                        << "' -n 50000000 -q -o '" << out << "' &\n"
                        << "pid=$!\nsleep 1.5\nkill -" << name << " \"$pid\"\n"
                        << "( sleep 60; kill -KILL \"$pid\" 2>/dev/null ) &\n"
                        << "wait \"$pid\"\necho $? > '" << (dir / "rc").string() << "'\n";
  ASSERT_EQ(std::system(("bash '" + script + "' >/dev/null 2>&1").c_str()), 0);
  // The shell reports a process ended by signal N as 128 + N.
  EXPECT_EQ(fixtures::read_file(dir / "rc"), std::to_string(128 + number) + "\n");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) {
    const auto file = e.path().filename().string();
    if (file != "rc" && file != "interrupt.sh") left.push_back(file);
  }
  EXPECT_TRUE(left.empty()) << "left behind: " << (left.empty() ? "" : left.front());
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(TermAndHup, GenerateSignal,
                         ::testing::Values(std::pair{"TERM", 15}, std::pair{"HUP", 1}),
                         [](const auto& p) { return std::string(p.param.first); });

TEST(GenerateCommand, AKilledRunsTemporaryIsRemovedByTheNextWrite) {
  const auto dir = fixtures::temp_dir("gen-kill9");
  const std::string out = (dir / "big.parquet").string();
  const std::string script = (dir / "kill.sh").string();
  std::ofstream(script) << "'" << MOUNTSCREEN_SCREEN_EXE << "' generate '" << kNominal
                        << "' -n 50000000 -q -o '" << out << "' &\n"
                        << "pid=$!\nsleep 1.5\nkill -KILL \"$pid\"\nwait \"$pid\" || true\n";
  ASSERT_EQ(std::system(("bash '" + script + "' >/dev/null 2>&1").c_str()), 0);
  std::size_t temporaries = 0;
  for (const auto& e : fs::directory_iterator(dir))
    temporaries += e.path().filename().string().rfind("big.parquet.tmp-", 0) == 0;
  ASSERT_EQ(temporaries, 1U) << "the premise: kill -9 leaves the temporary";
  const auto r = fixtures::run_screen("generate '" + kNominal + "' -n 200 -q -o '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"big.parquet", "kill.sh"}));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mountscreen
