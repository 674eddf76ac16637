#include "engine/screen/screening.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "grammar/parser.hpp"

namespace mountscreen::screen {

std::vector<expr::ColumnInfo> rule_columns(const io::Dataset& data) {
  std::vector<expr::ColumnInfo> out;
  for (const io::ColumnInfo& c : data.columns()) out.push_back({c.name, c.numeric});
  return out;
}

grammar::ParseResult parse_rules(const RuleSource& source) {
  return source.text ? grammar::parse_rules(*source.text, source.path)
                     : grammar::parse_rule_file(source.path);
}

namespace {

expr::RuleSet bind_parsed(const grammar::ParseResult& parsed, const io::Dataset& data,
                          const expr::BindOptions& options) {
  // Binding errors of the lines that parsed are reported with the syntax errors.
  expr::BindResult bound = expr::bind(parsed, rule_columns(data), options);
  if (!bound.rules) throw InputError(std::move(bound.diagnostics), parsed.file.text);
  return std::move(*bound.rules);
}

}  // namespace

expr::RuleSet load_rules(const RuleSource& source, const io::Dataset& data) {
  expr::BindOptions options;
  options.overrides = source.overrides;
  return bind_parsed(parse_rules(source), data, options);
}

expr::RuleSet load_rules(const std::string& path, const io::Dataset& data,
                         const expr::BindOptions& options) {
  return bind_parsed(grammar::parse_rule_file(path), data, options);
}

namespace {

// Where the limit comes from, in words. `first` (compare) names the rule set whose
// included values the default limit is a percentile of.
std::string limit_source(const LimitSpec& limit, const expr::RuleSet* first) {
  if (limit.value) return "given with --limit";
  if (limit.reference != nullptr) {
    return fmt::format("{:g}th percentile of {} over the setups {} includes", limit.percentile,
                       limit.reference->metric, limit.reference->path);
  }
  if (first != nullptr) {
    return fmt::format("{:g}th percentile of {} over the setups {} includes", limit.percentile,
                       first->metric, first->path);
  }
  return fmt::format("{:g}th percentile over the setups this rule set includes", limit.percentile);
}

}  // namespace

double limit_threshold(const LimitSpec& limit, const RuleSetRows* reference_rows,
                       const RuleSetRows& own_rows, std::string* source) {
  if (source) *source = limit_source(limit, nullptr);
  if (limit.value) return *limit.value;
  if (limit.reference != nullptr && reference_rows != nullptr) {
    return included_percentile(*reference_rows, limit.percentile);
  }
  return included_percentile(own_rows, limit.percentile);
}

namespace {

// What a scan that keeps no rows must gather for run_screen's thresholds, chosen from
// the bins of the rows scanned so far (a sample of the `total_rows` rows of every rank):
// for the limit, the rows near the limit-from rule set's percentile (or at the given
// --limit), in every rule set (each is measured at that limit); for each rule set's
// switch-over, the rows near the rank of its included count.
std::vector<std::vector<KeyRange>> threshold_ranges(const std::vector<MetricBins>& first,
                                                    std::size_t n_sets, const LimitSpec& limit,
                                                    std::int64_t total_rows) {
  // The share of the rows not yet scanned (at least: the sample counts valid rows only).
  const auto unseen = [&](const MetricBins& sample) {
    const auto seen = static_cast<double>(binned_counts(sample).valid);
    return total_rows > 0 ? 1.0 - seen / static_cast<double>(total_rows) : 1.0;
  };
  std::vector<std::vector<KeyRange>> ranges(first.size());
  KeyRange at_limit;
  if (limit.value) {
    at_limit.lo = at_limit.hi = order_key(*limit.value + 0.0);
  } else {
    const std::size_t from = limit.reference != nullptr ? first.size() - 1 : 0;
    at_limit = estimate_rank_keys(first[from], kValid | kIncluded, limit.percentile / 100.0, false,
                                  unseen(first[from]));
    ranges[from].push_back(at_limit);
  }
  for (std::size_t i = 0; i < n_sets; ++i) {
    if (!limit.value || !std::isnan(*limit.value)) ranges[i].push_back(at_limit);
    const Counts c = binned_counts(first[i]);
    const double share =
        c.valid > 0 ? static_cast<double>(c.included) / static_cast<double>(c.valid) : 0.5;
    ranges[i].push_back(estimate_rank_keys(first[i], kValid, share, true, unseen(first[i])));
  }
  return ranges;
}

// Reads the valid rows of `bins` of one rule set's metric again (a scan keeping only
// those), for the bins the first scan did not gather.
// `scale` is the first scan's, whose bins these are: its scale_without_data and the
// rule set's metric_bounds.
Regather regather_bins(const expr::RuleSet& set, const io::Dataset& data,
                       const ScreenOptions& options, const EvaluateOptions& scale,
                       std::size_t index) {
  if (options.keep_rows || options.per_row_detail) return {};
  std::vector<std::optional<std::pair<double, double>>> bounds;
  if (!scale.metric_bounds.empty()) bounds.push_back(scale.metric_bounds.at(index));
  return [&set, &data, executor = options.executor, without_data = scale.scale_without_data,
          bounds](const std::vector<std::size_t>& bins) {
    EvaluateOptions eo;
    eo.executor = executor;
    eo.scale_without_data = without_data;
    eo.metric_bounds = bounds;
    eo.metric_bins = true;
    eo.keep_rows = false;
    eo.gather = [&](const std::vector<MetricBins>& first) {
      std::vector<KeyRange> ranges;
      for (const std::size_t b : bins) ranges.push_back(first.front().scale.keys_of(b));
      return std::vector<std::vector<KeyRange>>{ranges};
    };
    std::vector<RuleSetRows> again = evaluate({&set}, data, eo);
    return std::move(again.front().gathered);
  };
}

// What the ranks' scans must agree on before they start, the same on every rank:
// per rule set the bounds of its metric over every rank's data from each rank's file
// statistics (none when a rank has none), and the rows of every rank.
struct AllRanks {
  std::vector<std::optional<std::pair<double, double>>> metric_bounds;
  std::int64_t rows = 0;
};

// Collective.
AllRanks all_ranks(const std::vector<const expr::RuleSet*>& sets, const io::Dataset& data,
                   dist::Reducer& reducer) {
  std::vector<double> lo, hi;
  std::vector<std::uint64_t> missing;  // per rule set, then the rows
  for (const expr::RuleSet* rs : sets) {
    const auto b = data.value_bounds(rs->columns.at(static_cast<std::size_t>(rs->metric_slot)));
    lo.push_back(b ? b->first : 0.0);
    hi.push_back(b ? b->second : 0.0);
    missing.push_back(b ? 0 : 1);
  }
  missing.push_back(static_cast<std::uint64_t>(data.num_rows()));
  reducer.min(lo);
  reducer.max(hi);
  reducer.sum(missing);
  AllRanks out;
  for (std::size_t i = 0; i < sets.size(); ++i) {
    if (missing[i] == 0)
      out.metric_bounds.emplace_back(std::pair{lo[i], hi[i]});
    else
      out.metric_bounds.emplace_back(std::nullopt);
  }
  out.rows = static_cast<std::int64_t>(missing.back());
  return out;
}

// Sums every rank's counts into `rows` and `scan`: rows, requirement counts, metric
// bins (integers: the same sums in any order).
void add_up_ranks(std::vector<RuleSetRows>& rows, ScanStats& scan, dist::Reducer& reducer) {
  std::vector<std::uint64_t> v;
  const auto put = [&](const auto& xs) {
    for (const auto x : xs) v.push_back(static_cast<std::uint64_t>(x));
  };
  const auto take = [&](std::size_t& at, auto& xs) {
    for (auto& x : xs) x = static_cast<std::remove_reference_t<decltype(x)>>(v[at++]);
  };
  for (const RuleSetRows& r : rows) {
    v.push_back(r.n_rows);
    put(r.fails);
    put(r.alone);
    put(r.bins.included);
    put(r.bins.excluded);
  }
  put(std::array{scan.batches, scan.chunks_read, scan.chunks_skipped, scan.decided});
  reducer.sum(v);
  std::size_t at = 0;
  for (RuleSetRows& r : rows) {
    r.n_rows = static_cast<std::size_t>(v[at++]);
    take(at, r.fails);
    take(at, r.alone);
    take(at, r.bins.included);
    take(at, r.bins.excluded);
  }
  std::array<std::int64_t, 4> s{};
  take(at, s);
  scan = {s[0], s[1], s[2], s[3]};
}

}  // namespace

ScreenRun run_screen(const std::vector<const expr::RuleSet*>& sets, const io::Dataset& data,
                     const LimitSpec& limit, const ScreenOptions& options) {
  std::vector<const expr::RuleSet*> all = sets;
  if (limit.reference != nullptr) all.push_back(limit.reference);
  EvaluateOptions eo;
  eo.per_row_detail = options.per_row_detail;
  eo.executor = options.executor;
  ScanStats scan;
  eo.stats = &scan;
  eo.metric_bins = true;
  eo.keep_rows = options.keep_rows || options.per_row_detail;
  dist::Reducer* reducer = options.reducer;
  const bool ranks = reducer != nullptr && reducer->size() > 1;
  if (ranks && eo.keep_rows) throw std::logic_error("run_screen: rows are not kept across ranks");
  eo.scale_without_data = ranks;
  std::int64_t total_rows = data.num_rows();
  if (ranks) {
    AllRanks agreed = all_ranks(all, data, *reducer);
    eo.metric_bounds = std::move(agreed.metric_bounds);
    total_rows = agreed.rows;
  }
  if (!eo.keep_rows) {
    eo.gather = [&, total_rows](const std::vector<MetricBins>& first) {
      return threshold_ranges(first, sets.size(), limit, total_rows);
    };
  }
  std::vector<RuleSetRows> rows;
  if (reducer != nullptr) {
    reducer->settled([&] { rows = evaluate(all, data, eo); });
  } else {
    rows = evaluate(all, data, eo);
  }
  if (ranks) add_up_ranks(rows, scan, *reducer);

  // Every threshold from the bins counted during evaluation: the ranks to select are
  // announced first, so each rule set's rows are passed over once for all of them.
  std::vector<BinnedMetric> binned;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    binned.emplace_back(rows[i], options.executor, regather_bins(*all[i], data, options, eo, i),
                        reducer);
  }
  BinnedMetric* limit_from = nullptr;  // whose included values the limit is a percentile of
  if (!limit.value) limit_from = limit.reference != nullptr ? &binned.back() : &binned.front();
  if (limit_from != nullptr) limit_from->want_included_percentile(limit.percentile);
  for (std::size_t i = 0; i < sets.size(); ++i) {
    binned[i].want_switchover();
    if (limit.value) binned[i].want_at(*limit.value);
  }

  ScreenRun run;
  run.report.dataset = data.path();
  run.report.rows = static_cast<std::int64_t>(rows.front().n_rows);
  run.report.scan = scan;
  run.report.limit = limit.value ? *limit.value : limit_from->included_percentile(limit.percentile);
  run.report.limit_source = limit_source(limit, sets.size() > 1 ? sets.front() : nullptr);
  for (std::size_t i = 0; i < sets.size(); ++i) {
    RuleSetReport r;
    r.path = sets[i]->path;
    r.metric = sets[i]->metric;
    r.params = sets[i]->params;
    r.counts = binned[i].counts();
    for (std::size_t q = 0; q < sets[i]->requirements.size(); ++q) {
      r.requirements.push_back(
          {sets[i]->requirements[q].label, rows[i].fails[q], rows[i].alone[q]});
    }
    r.switchover = binned[i].switchover();
    r.limit = binned[i].at(run.report.limit);
    run.report.rule_sets.push_back(std::move(r));
  }
  for (const BinnedMetric& b : binned) run.report.passes += b.regathers();
  if (ranks) {
    // Each rank read again what its own first row group missed: the most passes any made.
    std::vector<double> passes{static_cast<double>(run.report.passes)};
    reducer->max(passes);
    run.report.passes = static_cast<int>(passes[0]);
  }
  if (limit.reference != nullptr) rows.pop_back();
  run.rows = std::move(rows);
  return run;
}

}  // namespace mountscreen::screen
