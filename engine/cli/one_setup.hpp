// Rules against one setup file (`screen RULES SETUP.toml`, `screen check RULES
// SETUP.toml`): the setup is analysed as `screen analyze` does, the rule set is bound
// to the quantity columns (docs/datasets.md) and every requirement is judged on that
// one row, with its margin (docs/screening.md, "One setup").
#pragma once

#include <map>
#include <string>

namespace mountscreen::cli {

// True when `path` names a setup file rather than a dataset: it ends in .toml.
bool is_setup_file(const std::string& path);

// Prints the verdict (text, or JSON when `json`) to stdout; returns the exit code.
// InputError for a bad setup or rule file.
int screen_one_setup(const std::string& rules_path, const std::string& setup_path,
                     const std::map<std::string, double>& overrides, bool json);

}  // namespace mountscreen::cli
