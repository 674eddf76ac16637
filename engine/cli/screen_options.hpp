// Command-line pieces shared by the screening subcommands (run, compare, tune).
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/dist/reducer.hpp"
#include "engine/io/dataset.hpp"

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

// A rank's share of a partitioned dataset with at least as many parts as ranks: its
// own contiguous run of parts, whose footers alone it reads (docs/scaling.md); the
// `parts` argument of io::Dataset::open. None for one rank, a file, or fewer parts
// than ranks (then take_rank_share takes its run of row groups).
std::optional<std::pair<std::size_t, std::size_t>> rank_parts(const std::string& data,
                                                              const dist::Reducer& reducer);
// Restricts `data` (opened from `path` with rank_parts) to this rank's contiguous run of
// row groups when it was not opened as a run of parts; nothing for one rank.
void take_rank_share(io::Dataset& data, const std::string& path, const dist::Reducer& reducer);

}  // namespace mountscreen::cli
