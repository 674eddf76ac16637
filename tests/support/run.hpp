// Runs the `screen` program as a user would, capturing stdout, stderr and the exit
// code. The program is started with posix_spawn and an argument list: no shell sits
// between the test and the program, so an argument reaches it exactly as written
// (spaces, quotes, $ and all).
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "tests/support/files.hpp"

extern char** environ;

namespace mountscreen::fixtures {

struct RunResult {
  int exit_code = -1;  // the program's exit code, or 128 + N when signal N ended it
  std::string out;
  std::string err;
};

// Starts `program` with `args` as argv[1...]; stdin is /dev/null, stdout and stderr go
// to the files `out` and `err` (created or truncated). Returns the child's pid; throws
// std::system_error when it cannot be started.
inline pid_t spawn_program(const std::string& program, const std::vector<std::string>& args,
                           const std::string& out, const std::string& err) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t io;
  posix_spawn_file_actions_init(&io);
  posix_spawn_file_actions_addopen(&io, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&io, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&io, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, program.c_str(), &io, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&io);
  if (rc != 0) throw std::system_error(rc, std::generic_category(), "posix_spawn " + program);
  return pid;
}

// Waits for `pid` to end; after `timeout` it is killed (SIGKILL) and waited for, so a
// hung program fails its test instead of stalling the suite. Returns its exit code,
// or 128 + N when signal N ended it (as a shell reports it).
inline int wait_exit_code(pid_t pid, std::chrono::seconds timeout = std::chrono::seconds(600)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) throw std::system_error(errno, std::generic_category(), "waitpid");
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

// `program args...`, waited for; its stdout and stderr whole.
inline RunResult run_program(const std::string& program, const std::vector<std::string>& args) {
  const TempDir dir("run");
  const std::string out = dir.file("stdout"), err = dir.file("stderr");
  RunResult r;
  r.exit_code = wait_exit_code(spawn_program(program, args, out, err));
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

// `screen args...`: the program this build made (a test registered with RUNS_SCREEN).
inline RunResult run_screen(const std::vector<std::string>& args) {
  return run_program(MOUNTSCREEN_SCREEN_EXE, args);
}

}  // namespace mountscreen::fixtures
