#include <fmt/format.h>

#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "engine/cli/commands.hpp"
#include "engine/diag/diagnostic.hpp"
#include "engine/diag/suggest.hpp"
#include "engine/dist/launch.hpp"
#include "engine/io/atomic_file.hpp"

namespace {

struct Command {
  const char* name;  // as the add function registers it
  void (*add)(CLI::App&, mountscreen::cli::Dispatch&);
  // Whether the command works across the ranks of an MPI run (Dispatch::reducer); the
  // others run on rank 0 alone, the other ranks exiting at once with status 0.
  bool distributed = false;
};

// In the order `screen --help` lists them.
constexpr Command kCommands[] = {
    {"analyze", mountscreen::cli::add_analyze_command},
    {"run", mountscreen::cli::add_screen_command, true},
    {"compare", mountscreen::cli::add_compare_command, true},
    {"tune", mountscreen::cli::add_tune_command, true},
    {"rank", mountscreen::cli::add_rank_command},
    {"suggest", mountscreen::cli::add_suggest_command},
    {"check", mountscreen::cli::add_check_command},
    {"generate", mountscreen::cli::add_generate_command, true},
    {"schema", mountscreen::cli::add_schema_command},
    {"inspect", mountscreen::cli::add_inspect_command},
    {"convert", mountscreen::cli::add_convert_command},
};

// SIGINT, SIGTERM and SIGHUP (Ctrl-C, `kill`, a batch scheduler ending the job): the
// temporaries of unfinished outputs are removed, then the signal ends the program as
// it would have (the exit status says which signal).
extern "C" void on_terminating_signal(int sig) {
  mountscreen::io::remove_temporaries_on_signal();
  constexpr char kMessage[] = "\nscreen: interrupted; unfinished output files removed\n";
  [[maybe_unused]] const auto n = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

const Command* find_command(const std::string& name) {
  for (const Command& c : kCommands) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

// A first word that names no subcommand is a rule file (`screen RULES DATA`) unless it
// looks like a mistyped command: a bare word (no '.', no '/') that is no existing file.
bool looks_like_command(const std::string& word) {
  if (word.empty() || word[0] == '-') return false;
  if (word.find_first_of("./") != std::string::npos) return false;
  std::error_code ec;
  return !std::filesystem::exists(word, ec);
}

mountscreen::Diagnostic unknown_command(const std::string& word) {
  std::vector<std::string> names;
  for (const Command& c : kCommands) names.emplace_back(c.name);
  names.emplace_back("help");
  mountscreen::Diagnostic d;
  d.code = "unknown-command";
  d.candidates = names;
  d.message = fmt::format("unknown command '{}'", word);
  if (const auto m = mountscreen::closest_match(word, names)) {
    d.message += fmt::format("; did you mean '{}'?", *m);
  }
  names.pop_back();
  d.hint = fmt::format(
      "the commands are {}; `screen help` describes them, and `screen RULES DATA` "
      "screens a dataset",
      fmt::join(names, ", "));
  return d;
}

// Prints the error of a run and returns its exit status. With several ranks, an error
// every rank has (settled, dist/reducer.hpp) is printed by rank 0 alone; one that
// only this rank has ends the whole run (MPI_Abort), lest the others wait for it.
int report_error(mountscreen::dist::Reducer& reducer, bool distributed, const std::string& text,
                 int status) {
  if (distributed && reducer.size() > 1 && !reducer.error_settled()) {
    fmt::print(stderr, "screen: rank {} of {}: {}", reducer.rank(), reducer.size(), text);
    reducer.abort(status);
  }
  if (reducer.rank() == 0) std::fputs(text.c_str(), stderr);
  return status;
}

// With MOUNTSCREEN_MPI_TRAFFIC set in the environment, rank 0 prints to stderr what the
// run's collectives moved, over all ranks (docs/scaling.md measures the model with it):
// one JSON line. Collective; only after a distributed command that ended without error.
void report_traffic(mountscreen::dist::Reducer& reducer) {
  if (std::getenv("MOUNTSCREEN_MPI_TRAFFIC") == nullptr) return;
  const mountscreen::dist::Traffic t = reducer.traffic();  // before the sum below
  std::vector<std::uint64_t> sum{t.collectives, t.bytes_sent, t.bytes_received};
  reducer.sum(sum);
  std::vector<double> most{static_cast<double>(t.bytes_sent),
                           static_cast<double>(t.bytes_received)};
  reducer.max(most);
  if (reducer.rank() != 0) return;
  fmt::print(
      stderr,
      "{{\"ranks\": {}, \"collectives_per_rank\": {}, \"bytes_sent\": {}, \"bytes_received\": {}, "
      "\"most_sent_by_a_rank\": {:.0f}, \"most_received_by_a_rank\": {:.0f}}}\n",
      reducer.size(), sum[0] / static_cast<std::uint64_t>(reducer.size()), sum[1], sum[2], most[0],
      most[1]);
}

int run_program(int argc, char** argv, mountscreen::dist::Reducer& reducer) {
  using namespace mountscreen;
  CLI::App app{"screen: requirement screening for powertrain mount setups (mountscreen)"};
  app.set_version_flag("--version", std::string("screen (mountscreen) ") + MOUNTSCREEN_VERSION);
  app.require_subcommand(1);
  cli::Dispatch dispatch;
  dispatch.reducer = &reducer;

  // `screen RULES DATA ...` is short for `screen run RULES DATA ...`: when the first
  // argument is neither an option nor a subcommand, insert `run`.
  std::vector<std::string> args(argv + 1, argv + argc);
  // `screen help [CMD]` is `screen [CMD] --help`.
  if (!args.empty() && args[0] == "help") {
    args.erase(args.begin());
    if (args.size() > 1) args.resize(1);
    args.emplace_back("--help");
  }
  if (!args.empty() && find_command(args[0]) == nullptr && looks_like_command(args[0])) {
    std::fputs(render_text(unknown_command(args[0])).c_str(), stderr);
    return cli::kExitBadInput;
  }
  if (!args.empty() && !args[0].empty() && args[0][0] != '-' && find_command(args[0]) == nullptr) {
    args.insert(args.begin(), "run");
  } else if (!args.empty() && args[0].size() > 1 && args[0][0] == '-' && args[0] != "-h" &&
             args[0] != "--help" && args[0] != "--version" &&
             std::none_of(args.begin(), args.end(),
                          [](const std::string& a) { return find_command(a) != nullptr; })) {
    // Options first (`screen --threads 2 RULES DATA`): run's options, as in the short form.
    args.insert(args.begin(), "run");
  }
  // Only the subcommand named is built (building all nine took about half a millisecond
  // of every short run); without one (--help, --version, nothing) all of them are.
  bool distributed = false;
  if (const Command* named = args.empty() ? nullptr : find_command(args[0])) {
    if (reducer.rank() != 0 && !named->distributed) return cli::kExitOk;
    distributed = named->distributed;
    named->add(app, dispatch);
  } else {
    for (const Command& c : kCommands) c.add(app, dispatch);
  }
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments last-first

  try {
    app.parse(args);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return cli::kExitBadInput;
  }

  // A signal the program was started with ignored (`nohup`, a background job's
  // SIGINT) stays ignored.
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    std::signal(sig, on_terminating_signal);
  }
  try {
    const int status = dispatch.run ? dispatch.run() : cli::kExitBadInput;
    if (distributed) report_traffic(reducer);
    return status;
  } catch (const InputError& e) {
    return report_error(reducer, distributed, render_text(e.diagnostics(), e.source_text()),
                        cli::kExitBadInput);
  } catch (const RunError& e) {
    return report_error(reducer, distributed, render_text(e.diagnostics()), cli::kExitFailure);
  } catch (const std::exception& e) {
    return report_error(reducer, distributed, fmt::format("screen: error: {}\n", e.what()),
                        cli::kExitFailure);
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mountscreen;
  // Under mpirun/srun the `screen` program becomes `screen-mpi` here (dist/launch.hpp).
  std::unique_ptr<dist::Reducer> reducer;
  try {
    reducer = dist::start(argc, argv);
  } catch (const InputError& e) {
    std::fputs(render_text(e.diagnostics()).c_str(), stderr);
    return cli::kExitBadInput;
  } catch (const RunError& e) {
    std::fputs(render_text(e.diagnostics()).c_str(), stderr);
    return cli::kExitFailure;
  }
  return run_program(argc, argv, *reducer);
}
