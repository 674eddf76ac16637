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
// Cost per column: a radix sort of the valid rows carrying the metric's positions, and
// one pass over the sorted rows for the counts at both thresholds and the ranks.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/discover/row_order.hpp"
#include "engine/discover/table.hpp"
#include "engine/exec/executor.hpp"

namespace mountscreen::discover {

enum class Objective { switch_over, limit };

struct RankEntry {
  std::string column;
  std::vector<std::string> twins;  // columns equal to this one row for row
  std::string direction;           // "<=" or ">="
  double threshold = 0.0;
  Figures figures;        // of `column direction threshold`
  double spearman = 0.0;  // NaN when undefined
  [[nodiscard]] double objective(Objective o) const;
};

struct Skipped {
  std::string column, reason;
};

struct RankRequest {
  Target target;
  bool params = false;  // also the varied mount parameters
  Objective objective = Objective::switch_over;
  exec::Executor* executor = nullptr;  // the search's threads (not owned; null: the caller's)
  RowMask rows;                        // the rows to count (empty: all); n applies to them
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

// Reads and ranks the columns one at a time per thread (memory: the metric, its order,
// and per thread one column and its sort, 8 + 16 bytes per row; 8 more for a column
// with NaN where the metric has a value). Twins are compared afterwards, read again.
RankResult rank(const io::Dataset& data, const RankRequest& request);

// What every column of one ranking shares: the metric per row, the rows counted, the
// inclusion n and the limit; the metric's order over its valid rows and its switch-over
// threshold, computed once.
struct RankContext {
  RankContext(const std::vector<double>& metric, RowMask mask, std::int64_t n, double limit);
  const std::vector<double>& metric;  // not owned; outlives this
  RowMask mask;
  std::int64_t n = 0;
  double limit = 0.0;
  std::int64_t valid = 0;    // rows with a metric (in the mask)
  double switch_over = 0.0;  // the metric's n-th smallest over them
  MetricOrder order;         // the metric's order over them
  std::int64_t bt = 0;       // of them, with metric <= switch_over
  std::int64_t bl = 0;       // of them, with metric <= limit
};

// A column's working memory, reused from column to column (one per thread).
struct RankScratch {
  std::vector<std::uint64_t> items, scratch;
  MetricOrder local;  // the metric's order over a column's own valid rows
  std::vector<std::pair<double, std::uint64_t>> run;
  std::vector<std::uint32_t> order;  // rows in the column's order, for the rare slow paths
};

// One column's entry, from its values per row. Empty `skipped` unless skipped (a
// constant column, too few valid rows). One radix sort of the valid rows carrying
// their metric positions, then one pass in the column's order gives the thresholds'
// counts and Spearman's rho (screen::at_from_counts; a tie at a threshold that takes
// every row in is measured with screen::switchover itself).
// `bounds`: the smallest and largest non-NaN value of `values` when the caller knows
// them (a file's statistics); they only shape the sort's keys (KeyMap), so a wrong hint
// costs time, never the result. Without, one pass finds them.
RankEntry rank_column(const std::string& name, const std::vector<double>& values,
                      const RankContext& ctx, Objective objective, std::string* skipped,
                      RankScratch& scratch, std::optional<std::pair<double, double>> bounds);
RankEntry rank_column(const std::string& name, const std::vector<double>& values,
                      const RankContext& ctx, Objective objective, std::string* skipped);

// Spearman's rank correlation over the rows where both are non-NaN and mask holds.
double spearman(const std::vector<double>& a, const std::vector<double>& b, const RowMask& mask);

// "switch-over" or "limit", as the reports name the objective.
std::string objective_name(Objective o);

}  // namespace mountscreen::discover
