// Whole-or-nothing outputs (engine/io/atomic_file.hpp).
#include "engine/io/atomic_file.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "engine/diag/diagnostic.hpp"
#include "tests/support/files.hpp"

namespace mountscreen::io {
namespace {

namespace fs = std::filesystem;

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

std::string host() {
  char buf[256] = {};
  ::gethostname(buf, sizeof buf - 1);
  std::string h(buf);
  for (char& c : h) {
    if (c == '/' || c == '-') c = '_';
  }
  return h;
}

// The pid of a process that has ended (a child that exits at once, reaped).
pid_t ended_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

TEST(AtomicFile, WritesAndReplacesWhole) {
  const fixtures::TempDir tmp("atomic-file");
  const std::filesystem::path& dir = tmp.path();
  const std::string path = (dir / "out.txt").string();
  write_file_atomically(path, "first version, longer than the second\n");
  write_file_atomically(path, "second\n");
  EXPECT_EQ(fixtures::read_file(path), "second\n");
  EXPECT_EQ(entries(dir), 1U);  // no temporary left beside it
}

TEST(AtomicFile, UncommittedLeavesNothingAndKeepsTheOldFile) {
  const fixtures::TempDir tmp("atomic-file-unwind");
  const std::filesystem::path& dir = tmp.path();
  const std::string path = (dir / "out.txt").string();
  write_file_atomically(path, "old");
  try {
    AtomicFile f(path);
    f.write("half of the new");
    EXPECT_EQ(entries(dir), 2U);  // the temporary, beside the target
    throw std::runtime_error("the run fails before commit");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(fixtures::read_file(path), "old");
  EXPECT_EQ(entries(dir), 1U);
}

TEST(AtomicFile, FailureIsARunErrorNamingTheTarget) {
  const fixtures::TempDir tmp("atomic-file-fail");
  const std::filesystem::path& dir = tmp.path();
  // The target is a directory: the rename over it fails after the text was written.
  fs::create_directories(dir / "taken");
  try {
    write_file_atomically((dir / "taken").string(), "text");
    ADD_FAILURE() << "no error";
  } catch (const RunError& e) {
    EXPECT_EQ(e.diagnostics().items().front().code, "write-failed");
    EXPECT_EQ(e.diagnostics().items().front().span.file, (dir / "taken").string());
  }
  EXPECT_TRUE(fs::is_directory(dir / "taken"));
  EXPECT_EQ(entries(dir), 1U);
  // No such directory: nothing can be created at all.
  EXPECT_THROW(write_file_atomically((dir / "missing" / "out.txt").string(), "text"), RunError);
  EXPECT_EQ(entries(dir), 1U);
}

TEST(AtomicFile, RemovesTheTemporariesOfEndedRunsOnly) {
  const fixtures::TempDir tmp("atomic-file-stale");
  const std::filesystem::path& dir = tmp.path();
  const std::string path = (dir / "data.parquet").string();
  const std::string dead = path + ".tmp-" + host() + "-" + std::to_string(ended_pid()) + "-AbC123";
  const std::string alive = path + ".tmp-" + host() + "-" + std::to_string(::getppid()) + "-XyZ789";
  const std::string other_host = path + ".tmp-elsewhere-" + std::to_string(ended_pid()) + "-Q1w2E3";
  const std::string other_target = (dir / "other.parquet").string() + ".tmp-" + host() + "-" +
                                   std::to_string(ended_pid()) + "-R4t5Y6";
  for (const auto& p : {dead, alive, other_host, other_target}) std::ofstream(p) << "partial";
  AtomicFile f(path);
  EXPECT_EQ(f.stale_temporaries_removed(), std::vector<std::string>{dead});
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(alive)) << "a running process's temporary was removed";
  EXPECT_TRUE(fs::exists(other_host)) << "another host's temporary was removed";
  EXPECT_TRUE(fs::exists(other_target));
  f.write("x");
  f.commit();
  EXPECT_EQ(fixtures::read_file(path), "x");
}

TEST(AtomicFile, SignalCleanupRemovesOpenTemporaries) {
  const fixtures::TempDir tmp("atomic-file-signal");
  const std::filesystem::path& dir = tmp.path();
  {
    AtomicFile a((dir / "a.txt").string());
    AtomicFile b((dir / "b.txt").string());
    a.write("a");
    EXPECT_EQ(entries(dir), 2U);
    remove_temporaries_on_signal();
    EXPECT_EQ(entries(dir), 0U);
  }
  // A file opened after the cleanup is not affected by the one before.
  write_file_atomically((dir / "c.txt").string(), "c");
  EXPECT_EQ(entries(dir), 1U);
}

}  // namespace
}  // namespace mountscreen::io
