// What discovery reads of a dataset, and the pieces rank and suggest share: the
// candidate columns, columns held in memory, the held-out split, the inclusion count
// and the scoring of one included set with screen's metrics (docs/discovery.md).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "engine/exec/executor.hpp"
#include "engine/io/dataset.hpp"
#include "engine/screen/metrics.hpp"

namespace mountscreen::discover {

// The numeric columns a search may use: every one but the metric, `id` and `status`;
// the varied mount parameters (the `mountscreen.parameters` metadata of a generated
// dataset) only with `params`. Throws InputError (discover-no-column) when none is left.
std::vector<std::string> candidate_columns(const io::Dataset& data, const std::string& metric,
                                           bool params);

// The units of the columns (`mountscreen.units` metadata), "" when unknown.
std::string column_unit(const io::Dataset& data, const std::string& column);

// Columns held in memory, one double per row in file order (NaN: NULL or NaN).
// Memory: 8 bytes per row and column.
struct Table {
  std::int64_t rows = 0;
  std::vector<double> metric;
  std::vector<std::int64_t> ids;  // the `id` column, else the row index
  std::vector<std::string> names;
  std::vector<std::vector<double>> values;  // per name

  [[nodiscard]] const std::vector<double>& column(const std::string& name) const;
};

// Reads the metric, the ids and `names` (every batch). Batches are read in order (the reader
// decodes each on its own threads).
Table read_table(const io::Dataset& data, const std::string& metric,
                 const std::vector<std::string>& names);

// Reads `names` alone (no metric, no ids) into `out` (resized to names.size()).
void read_columns(const io::Dataset& data, const std::vector<std::string>& names,
                  std::vector<std::vector<double>>& out);

// The held-out split: a row is in the check part when a hash of (id, seed) falls
// below `holdout` (0..1), so the split depends on the ids alone, not on row order.
bool in_check_part(std::int64_t id, double holdout, std::uint64_t seed);
// A deterministic uniform draw in [0, 1) from (id, seed).
double id_uniform(std::int64_t id, std::uint64_t seed);

// Which rows a figure counts (per row: 1 = counted); empty: all of them.
using RowMask = std::vector<std::uint8_t>;

// The figures of one included set, exactly as `screen` reports them: the rows are put
// into a screen::RuleSetRows (metric NaN where `valid` is 0) and measured with
// screen::switchover and screen::at_threshold. `limit` NaN: no limit figures.
struct Figures {
  screen::Counts counts;
  screen::Switchover switch_over;
  std::optional<screen::AtThreshold> limit;
};

// A reusable workspace for scoring included sets over one metric (one per thread): a
// screen::RuleSetRows holding a copy of the metric; the caller fills its flags
// (screen::kValid | screen::kIncluded per row) and asks for the figures.
class Scorer {
 public:
  explicit Scorer(const std::vector<double>& metric);
  [[nodiscard]] std::uint8_t* flags() { return rows_.flags.data(); }
  [[nodiscard]] std::size_t rows() const { return rows_.flags.size(); }
  // The figures of the flags as they stand; `limit` NaN: none at a limit.
  [[nodiscard]] Figures score(double limit) const;

 private:
  screen::RuleSetRows rows_;
};

// Runs fn(0..n-1) on `executor`'s threads (null: on the caller's, in order), with
// its first-error rule (engine/exec/executor.hpp).
void parallel_for(std::size_t n, exec::Executor* executor,
                  const std::function<void(std::size_t)>& fn);

// The inclusion count every candidate is scored at.
struct Inclusion {
  std::optional<std::int64_t> included;  // --included N
  std::optional<double> fraction;        // --fraction F (of the valid rows)
  std::string reference;                 // --match-included REF.req
};

[[noreturn]] void bad_input(const std::string& code, std::string message, std::string hint);

}  // namespace mountscreen::discover

namespace mountscreen::discover {

// What every candidate is scored at: the inclusion count, the reference's per-row
// inclusion (--match-included) and the limit threshold.
struct Target {
  std::string metric;
  std::int64_t n = 0;                         // included setups (whole dataset)
  std::string n_source;                       // how n was chosen, in words
  std::string reference;                      // REF.req of --match-included, or ""
  std::vector<std::uint8_t> reference_flags;  // per row: screen::kValid | kIncluded of REF
  double limit = std::numeric_limits<double>::quiet_NaN();  // NaN: no limit figures
  std::string limit_source;
  std::string limit_reference;  // the rule file the limit is a percentile over, or ""
  double percentile = 95.0;
};

struct LimitChoice {
  std::optional<double> value;  // --limit
  std::string from;             // --limit-from REF.req
  double percentile = 95.0;
};

// Resolves the inclusion and the limit over the whole dataset: REF.req files are bound
// (InputError when they do not bind) and evaluated. Without a limit option the limit
// comes from the --match-included reference, as --limit-from would; with neither there
// are no limit figures. `metric` is used when no rule file names one. Throws InputError:
// discover-inclusion (n outside [1, rows - 1]), discover-no-valid-row (every row invalid).
Target resolve_target(const io::Dataset& data, const Inclusion& inclusion, const LimitChoice& limit,
                      const std::string& metric);

// n checked against the valid rows (`valid`): InputError discover-inclusion.
void check_inclusion(std::int64_t n, std::int64_t valid, const std::string& source);

}  // namespace mountscreen::discover
