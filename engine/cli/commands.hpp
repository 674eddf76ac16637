// Subcommand registration for `screen`. Each subcommand lives in its own source
// file and adds itself to the CLI11 application; the callback it stores in `run`
// is invoked by main() after parsing. Exit codes: 0 ok, 1 the run failed,
// 2 bad usage or bad input (see docs/cli.md).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <string>

#include "engine/dist/reducer.hpp"

namespace mountscreen::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

// `--threads N` of every command that computes: the size of the run's executor
// (exec::Executor; 0, the default: the CPUs this process may use).
inline void add_threads_option(CLI::App* sub, int& threads) {
  sub->add_option("--threads", threads,
                  "Threads to compute on (default 0: the CPUs this process may use)")
      ->check(CLI::NonNegativeNumber);
}

// "1 thread", "2 threads": `n` and the noun in the number it needs.
inline std::string count_of(std::uint64_t n, const std::string& singular,
                            const std::string& plural = {}) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural.empty() ? singular + "s" : plural);
}

// Filled by the subcommand that was selected on the command line.
struct Dispatch {
  std::function<int()> run;
  // The ranks of this run (main owns it): one process, or one rank of an MPI run.
  dist::Reducer* reducer = nullptr;
};

void add_analyze_command(CLI::App& app, Dispatch& dispatch);
void add_schema_command(CLI::App& app, Dispatch& dispatch);
void add_generate_command(CLI::App& app, Dispatch& dispatch);
void add_screen_command(CLI::App& app, Dispatch& dispatch);
void add_compare_command(CLI::App& app, Dispatch& dispatch);
void add_tune_command(CLI::App& app, Dispatch& dispatch);
void add_check_command(CLI::App& app, Dispatch& dispatch);
void add_inspect_command(CLI::App& app, Dispatch& dispatch);
void add_convert_command(CLI::App& app, Dispatch& dispatch);
void add_rank_command(CLI::App& app, Dispatch& dispatch);
void add_suggest_command(CLI::App& app, Dispatch& dispatch);

}  // namespace mountscreen::cli
