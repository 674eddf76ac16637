// Command-line pieces shared by the screening subcommands (run, compare, tune).
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mountscreen::cli {

struct LimitOptions {
  std::optional<double> limit;
  std::string limit_from;
  double percentile = 95.0;
};

void add_limit_options(CLI::App* sub, LimitOptions& o);

// `--set` values, one map of param overrides per rule file (in the order of `files`).
// `--set FILE:NAME=VALUE` sets NAME in the rule file FILE names (its path as given,
// its file name, or its file name without .req); `--set NAME=VALUE` sets NAME in every
// file that declares it, and when none does, in all of them, so that the binder
// reports the unknown param (with a suggestion). A file-qualified value wins over a
// plain one. InputError `bad-set` for a malformed value or a FILE that names none of
// `files` (or several).
std::vector<std::map<std::string, double>> parse_sets(const std::vector<std::string>& sets,
                                                      const std::vector<std::string>& files);

}  // namespace mountscreen::cli
