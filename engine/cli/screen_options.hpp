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

// The dataset at `path` as this rank reads it (one process: all of it). A partitioned
// dataset with at least as many parts as ranks: the rank's own contiguous run of parts,
// whose footers alone it reads (docs/scaling.md); else the rank's contiguous run of row
// groups (io::Dataset::restrict_batches). Throws as io::Dataset::open.
io::Dataset open_rank_share(const std::string& path, exec::Executor* executor,
                            Diagnostics* warnings, const dist::Reducer& reducer);

}  // namespace mountscreen::cli
