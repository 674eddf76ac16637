// The text and JSON renderings of a screening report (docs/screening.md): what
// `screen` and `compare` print, with `--format text|json`.
#pragma once

#include <string>

#include "engine/screen/screening.hpp"

namespace mountscreen::report {

// One rule set's report as text (every rule set in turn when there are several).
std::string render_text(const screen::ScreenReport& r);
// One rule set: its object; several (compare): {"dataset", "n_total", "limit", "rule_sets",
// "scan"}.
std::string render_json(const screen::ScreenReport& r);
// The paper's Table 2: one column per rule set.
std::string render_compare_text(const screen::ScreenReport& r);

}  // namespace mountscreen::report
