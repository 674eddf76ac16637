// The per-setup table of `screen --explain OUT.parquet|csv`.
#pragma once

#include <string>
#include <vector>

#include "engine/io/dataset.hpp"
#include "engine/screen/screening.hpp"

namespace mountscreen::report {

// Writes one row per setup of `run` (evaluated with ScreenOptions::per_row_detail):
// `id`, the metric's value (a column named like the metric; NULL when NaN or NULL),
// `acceptable_at_limit` (metric <= the limit; NULL when either is undefined), then
// per rule set: `valid`, `included`, `acceptable_at_switch_over` (metric <= its
// switch-over threshold; NULL when undefined), `first_failing` (NULL if none) and
// `margin_<label>` per requirement (NULL when it cannot be judged). With several rule
// sets (compare) each group's names start with the rule file's name without .req and
// a dot (`new.included`). CSV when the path ends in .csv, else Parquet; written
// atomically.
void write_explain(const std::string& path, const std::vector<const expr::RuleSet*>& sets,
                   const screen::ScreenRun& run, const io::Dataset& data);

// The same rows and columns as one table in memory (the Python module's explain=True).
io::Table explain_table(const std::vector<const expr::RuleSet*>& sets, const screen::ScreenRun& run,
                        const io::Dataset& data);

}  // namespace mountscreen::report
