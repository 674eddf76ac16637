// Command-line pieces shared by the discovery subcommands (rank, suggest).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "engine/discover/rank.hpp"

namespace mountscreen::cli {

struct DiscoverCliOptions {
  std::string data;
  discover::Inclusion inclusion;
  discover::LimitChoice limit;
  std::string metric = "VDV";
  std::string objective = "switch-over";
  bool params = false;
  int threads = 0;
  std::string format = "text";
};

void add_discover_options(CLI::App* sub, DiscoverCliOptions& o);
// The inclusion and the limit; InputError for conflicting options.
discover::Target resolve(const io::Dataset& data, const DiscoverCliOptions& o);
discover::Objective objective(const DiscoverCliOptions& o);

}  // namespace mountscreen::cli
