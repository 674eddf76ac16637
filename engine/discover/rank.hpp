// `screen rank DATA`: for every candidate column c, the best single requirement
// `c <= t` or `c >= t` at the target inclusion n (docs/discovery.md).
//
// `c <= t` with n included keeps the n smallest values of c, so t is the midpoint
// between the n-th and (n+1)-th smallest (a tie there includes them all, and the
// figures say so); `c >= t` keeps the n largest. Each direction's included set is
// measured with screen's own metrics (screen::switchover, screen::at_threshold), so
// the figures are exactly what `screen` prints for the rule `require c <= t`. At
// equal inclusion the switch-over threshold is the metric's n-th smallest value
// whatever the rule, so the ranking compares rules on one threshold.
// Spearman's rho: Pearson's correlation of the average ranks of c and the metric.
// Cost per column: two selections and a sort (for rho) of the valid rows.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/discover/table.hpp"

namespace mountscreen::discover {

enum class Objective { switch_over, limit };

struct RankEntry {
  std::string column;
  std::vector<std::string> twins;  // columns equal to this one row for row
  std::string direction;           // "<=" or ">="
  double threshold = 0.0;
  Figures figures;                 // of `column direction threshold`
  double spearman = 0.0;           // NaN when undefined
  [[nodiscard]] double objective(Objective o) const;
};

struct Skipped {
  std::string column, reason;
};

struct RankRequest {
  Target target;
  bool params = false;  // also the varied mount parameters
  Objective objective = Objective::switch_over;
  int threads = 0;
  RowMask rows;  // the rows to count (empty: all); n applies to them
  // Restrict to these columns (empty: every candidate column).
  std::vector<std::string> columns;
};

struct RankResult {
  std::string dataset;
  std::int64_t n_rows = 0;
  Target target;
  Objective objective = Objective::switch_over;
  std::vector<RankEntry> columns;  // best first
  std::vector<Skipped> skipped;
};

// Reads the columns in groups (memory: the metric, the ids and 16 columns at a time).
RankResult rank(const screen::Dataset& data, const RankRequest& request);

// One column's entry, from its values and the metric (both per row); `mask` as
// RankRequest::rows. Empty `reason` when skipped (a constant column, too few rows).
RankEntry rank_column(const std::string& name, const std::vector<double>& values,
                      const std::vector<double>& metric, const RowMask& mask, std::int64_t n,
                      double limit, Objective objective, std::string* skipped);

// Spearman's rank correlation over the rows where both are non-NaN and mask holds.
double spearman(const std::vector<double>& a, const std::vector<double>& b, const RowMask& mask);

std::string render_text(const RankResult& r, std::size_t top);
std::string render_json(const RankResult& r, std::size_t top);

// Shared with suggest's renderers.
std::string objective_name(Objective o);

}  // namespace mountscreen::discover
