#include "engine/screen/screening.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/expr/reference.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/io/csv/csv_writer.hpp"
#include "engine/io/parquet/writer.hpp"
#include "grammar/parser.hpp"

namespace mountscreen::screen {

expr::RuleSet load_rules(const std::string& path, const Dataset& data,
                         const expr::BindOptions& options) {
  // Binding errors of the lines that parsed are reported with the syntax errors.
  const grammar::ParseResult parsed = grammar::parse_rule_file(path);
  expr::BindResult bound = expr::bind(parsed, data.columns(), options);
  if (!bound.rules) throw InputError(std::move(bound.diagnostics), parsed.file.text);
  return std::move(*bound.rules);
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
// the first batch: for the limit, the rows near the limit-from rule set's percentile
// (or at the given --limit), in every rule set (each is measured at that limit); for
// each rule set's switch-over, the rows near the rank of its included count.
std::vector<std::vector<KeyRange>> threshold_ranges(const std::vector<MetricBins>& first,
                                                    std::size_t n_sets, const LimitSpec& limit) {
  std::vector<std::vector<KeyRange>> ranges(first.size());
  KeyRange at_limit;
  if (limit.value) {
    at_limit.lo = at_limit.hi = order_key(*limit.value + 0.0);
  } else {
    const std::size_t from = limit.reference != nullptr ? first.size() - 1 : 0;
    at_limit = estimate_rank_keys(first[from], kValid | kIncluded, limit.percentile / 100.0);
    ranges[from].push_back(at_limit);
  }
  for (std::size_t i = 0; i < n_sets; ++i) {
    if (!limit.value || !std::isnan(*limit.value)) ranges[i].push_back(at_limit);
    const Counts c = binned_counts(first[i]);
    const double share =
        c.valid > 0 ? static_cast<double>(c.included) / static_cast<double>(c.valid) : 0.5;
    ranges[i].push_back(estimate_rank_keys(first[i], kValid, share));
  }
  return ranges;
}

// Reads the valid rows of `bins` of one rule set's metric again (a scan keeping only
// those), for the bins the first scan did not gather.
Regather regather_bins(const expr::RuleSet& set, const Dataset& data,
                       const ScreenOptions& options) {
  if (options.keep_rows || options.per_row_detail) return {};
  return [&set, &data, executor = options.executor](const std::vector<std::size_t>& bins) {
    EvaluateOptions eo;
    eo.executor = executor;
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

// One evaluation of the rule sets and the report from it.
ScreenRun screen_pass(const std::vector<const expr::RuleSet*>& sets, const Dataset& data,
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
  if (!eo.keep_rows) {
    eo.gather = [&](const std::vector<MetricBins>& first) {
      return threshold_ranges(first, sets.size(), limit);
    };
  }
  dist::Reducer* reducer = options.reducer;
  const bool ranks = reducer != nullptr && reducer->size() > 1;
  if (ranks && eo.keep_rows) throw std::logic_error("run_screen: rows are not kept across ranks");
  eo.scale_without_data = ranks;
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
    binned.emplace_back(rows[i], options.executor, regather_bins(*all[i], data, options), reducer);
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

}  // namespace

ScreenRun run_screen(const std::vector<const expr::RuleSet*>& sets, const Dataset& data,
                     const LimitSpec& limit, const ScreenOptions& options) {
  return screen_pass(sets, data, limit, options);
}

namespace {

std::string num(double v) {
  if (std::isnan(v)) return "undefined";
  return fmt::format("{:.6g}", v + 0.0);  // + 0.0: -0 prints as 0
}

std::string pct(double v) {
  if (std::isnan(v)) return "undefined";
  return fmt::format("{:.1f} %", 100.0 * v);
}

nlohmann::ordered_json jnum(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

nlohmann::ordered_json threshold_json(const AtThreshold& a) {
  return {{"value", jnum(a.threshold)},
          {"BT", a.bt},
          {"AT_I", a.at_i},
          {"BT_E", a.bt_e},
          {"RPI", jnum(a.rpi)},
          {"precision", jnum(a.precision)},
          {"recall", jnum(a.recall)}};
}

}  // namespace

namespace {

// "1 row", "2 rows": the count and the noun in the number it needs.
std::string count_of(std::int64_t n, const std::string& singular, const std::string& plural = {}) {
  return fmt::format("{} {}", n, n == 1 ? singular : plural.empty() ? singular + "s" : plural);
}

std::string scan_text(const ScanStats& s, int passes) {
  std::string out;
  if (passes > 1) {
    out += fmt::format(
        "Scan      {} passes: the first row group was no fair sample of the metric (sorted rows?), "
        "so the data were read again for the bins it missed\n",
        passes);
  }
  if (s.chunks_skipped == 0 && s.decided == 0) return out;
  return out + fmt::format(
                   "Scan      {}; {} read, {} skipped; {} decided by row-group statistics\n",
                   count_of(s.batches, "batch", "batches"), count_of(s.chunks_read, "column chunk"),
                   s.chunks_skipped, count_of(s.decided, "(batch, requirement) pair"));
}

nlohmann::ordered_json scan_json(const ScanStats& s, int passes) {
  return {{"passes", passes},
          {"batches", s.batches},
          {"column_chunks_read", s.chunks_read},
          {"column_chunks_skipped", s.chunks_skipped},
          {"decided_by_statistics", s.decided}};
}

}  // namespace

std::string render_text(const ScreenReport& r) {
  std::string out;
  for (const auto& s : r.rule_sets) {
    out += fmt::format("Rule set  {}   (metric {}, lower is better)\n", s.path, s.metric);
    out += fmt::format("Dataset   {}   ({})\n", r.dataset, count_of(r.rows, "row"));
    if (!s.params.empty()) {
      out += "Params   ";
      for (const auto& p : s.params)
        out += fmt::format(" {} = {:g}{}", p.name, p.value, p.overridden ? " (--set)" : "");
      out += "\n";
    }
    const Counts& c = s.counts;
    out += fmt::format(
        "\nRows      {} total: {} valid, {} invalid (NaN or NULL in a referenced value)\n", c.total,
        c.valid, c.invalid);
    out += fmt::format("Included  {}    Excluded  {}\n", c.included, c.excluded);
    out += "\nRequirement            fails   alone excludes\n";
    for (const auto& q : s.requirements)
      out += fmt::format("  {:<20} {:>7} {:>16}\n", q.label, q.fails, q.alone);
    out +=
        fmt::format("\nLimit threshold  {} = {}   ({})\n", s.metric, num(r.limit), r.limit_source);
    out += fmt::format("  BT {}   AT-I {}   BT-E {}   RPI {}\n", s.limit.bt, s.limit.at_i,
                       s.limit.bt_e, num(s.limit.rpi));
    out += fmt::format("  precision {}   recall {}   (included vs acceptable, {} <= {})\n",
                       pct(s.limit.precision), pct(s.limit.recall), s.metric, num(r.limit));
    if (s.switchover.defined) {
      const AtThreshold& a = s.switchover.at;
      out += fmt::format("Switch-over      {} = {}\n", s.metric, num(a.threshold));
      out +=
          fmt::format("  BT {}   AT-I {}   BT-E {}   RPI {}\n", a.bt, a.at_i, a.bt_e, num(a.rpi));
    } else {
      out += fmt::format("Switch-over      undefined: {}\n", s.switchover.reason);
    }
    out += "\n";
  }
  out += scan_text(r.scan, r.passes);
  return out;
}

static nlohmann::ordered_json rule_set_json(const ScreenReport& r, const RuleSetReport& s) {
  nlohmann::ordered_json js;
  js["rules"] = s.path;
  js["dataset"] = r.dataset;
  js["metric"] = s.metric;
  js["params"] = nlohmann::ordered_json::object();
  for (const auto& p : s.params) js["params"][p.name] = p.value;
  js["n_total"] = s.counts.total;
  js["n_valid"] = s.counts.valid;
  js["n_invalid"] = s.counts.invalid;
  js["n_included"] = s.counts.included;
  js["n_excluded"] = s.counts.excluded;
  js["requirements"] = nlohmann::ordered_json::array();
  for (const auto& q : s.requirements) {
    js["requirements"].push_back(
        {{"label", q.label}, {"n_fails", q.fails}, {"n_alone_excludes", q.alone}});
  }
  nlohmann::ordered_json limit = threshold_json(s.limit);
  limit["source"] = r.limit_source;
  js["limit"] = std::move(limit);
  if (s.switchover.defined) {
    js["switch_over"] = threshold_json(s.switchover.at);
  } else {
    js["switch_over"] = {{"value", nullptr}, {"reason", s.switchover.reason}};
  }
  js["scan"] = scan_json(r.scan, r.passes);
  return js;
}

std::string render_json(const ScreenReport& r) {
  // One rule set: its object; several (compare): {"limit", "rule_sets": [...]}.
  if (r.rule_sets.size() == 1) return rule_set_json(r, r.rule_sets.front()).dump(2) + "\n";
  nlohmann::ordered_json j;
  j["dataset"] = r.dataset;
  j["n_total"] = r.rows;
  j["limit"] = {{"value", jnum(r.limit)}, {"source", r.limit_source}};
  j["rule_sets"] = nlohmann::ordered_json::array();
  for (const auto& s : r.rule_sets) j["rule_sets"].push_back(rule_set_json(r, s));
  j["scan"] = scan_json(r.scan, r.passes);
  return j.dump(2) + "\n";
}

std::string render_compare_text(const ScreenReport& r) {
  std::string out;
  out += fmt::format("Dataset {} ({}); limit threshold {} ({})\n\n", r.dataset,
                     count_of(r.rows, "row"), num(r.limit), r.limit_source);
  constexpr int kLabel = 28, kCol = 22;
  auto row = [&](const std::string& label, auto&& cell) {
    out += fmt::format("{:<{}}", label, kLabel);
    for (const auto& s : r.rule_sets) out += fmt::format("{:>{}}", cell(s), kCol);
    out += "\n";
  };
  row("", [](const RuleSetReport& s) {
    const auto slash = s.path.find_last_of('/');
    return slash == std::string::npos ? s.path : s.path.substr(slash + 1);
  });
  row("valid setups", [](const RuleSetReport& s) { return std::to_string(s.counts.valid); });
  row("included", [](const RuleSetReport& s) { return std::to_string(s.counts.included); });
  row("AT-I at limit", [](const RuleSetReport& s) { return std::to_string(s.limit.at_i); });
  row("BT-E at limit", [](const RuleSetReport& s) { return std::to_string(s.limit.bt_e); });
  row("limit requirement index", [](const RuleSetReport& s) { return num(s.limit.rpi); });
  row("switch-over threshold", [](const RuleSetReport& s) {
    return s.switchover.defined ? num(s.switchover.at.threshold) : std::string("undefined");
  });
  row("switch-over req. index", [](const RuleSetReport& s) {
    return s.switchover.defined ? num(s.switchover.at.rpi) : std::string("undefined");
  });
  out += '\n';
  out += scan_text(r.scan, r.passes);
  return out;
}

namespace {

// The prefix of a rule set's column group in a compare --explain: its file name
// without .req, made unique by a suffix.
std::vector<std::string> group_prefixes(const std::vector<const expr::RuleSet*>& sets) {
  std::vector<std::string> out;
  if (sets.size() == 1) return {""};
  for (const auto* rs : sets) {
    std::string stem = std::filesystem::path(rs->path).stem().string();
    std::string name = stem;
    for (int k = 2; std::find(out.begin(), out.end(), name + ".") != out.end(); ++k) {
      name = fmt::format("{}_{}", stem, k);
    }
    out.push_back(name + ".");
  }
  return out;
}

// `metric <= threshold`, NULL (validity 0) when either is NaN.
void push_acceptable(io::Column& col, double metric, double threshold) {
  const bool known = !std::isnan(metric) && !std::isnan(threshold);
  col.as<std::uint8_t>().push_back(known && metric <= threshold);
  col.validity.push_back(known ? 1 : 0);
}

}  // namespace

void write_explain(const std::string& path, const std::vector<const expr::RuleSet*>& sets,
                   const ScreenRun& run, const Dataset& data) {
  const expr::RuleSet& first = *sets.front();
  const double limit = run.report.limit;
  std::vector<io::ColumnDescriptor> schema;
  schema.push_back(io::make_descriptor("id", io::ValueType::int64, false));
  schema.push_back(io::make_descriptor(first.metric, io::ValueType::float64, true));
  schema.push_back(io::make_descriptor("acceptable_at_limit", io::ValueType::boolean, true));
  const auto prefixes = group_prefixes(sets);
  for (std::size_t k = 0; k < sets.size(); ++k) {
    const std::string& p = prefixes[k];
    schema.push_back(io::make_descriptor(p + "valid", io::ValueType::boolean, false));
    schema.push_back(io::make_descriptor(p + "included", io::ValueType::boolean, false));
    schema.push_back(
        io::make_descriptor(p + "acceptable_at_switch_over", io::ValueType::boolean, true));
    schema.push_back(io::make_descriptor(p + "first_failing", io::ValueType::string, true));
    for (const auto& q : sets[k]->requirements) {
      schema.push_back(io::make_descriptor(p + "margin_" + q.label, io::ValueType::float64, true));
    }
  }
  std::optional<io::parquet::ParquetWriter> parquet;
  std::optional<io::csv::CsvWriter> csv;
  if (io::csv::is_csv_path(path)) {
    csv.emplace(path, schema);
  } else {
    parquet.emplace(path, schema);
  }
  std::size_t row0 = 0;
  std::vector<double> values;
  for (std::size_t b = 0; b < data.num_batches(); ++b) {
    io::Table t;
    for (const auto& d : schema) {
      io::Column col;
      col.descriptor = d;
      col.values = io::make_values(d.value_type);
      t.columns.push_back(std::move(col));
    }
    std::size_t c0 = 3;  // the first column of the current rule set's group
    for (std::size_t k = 0; k < sets.size(); ++k) {
      const expr::RuleSet& rs = *sets[k];
      const RuleSetRows& rows = run.rows[k];
      const Switchover& so = run.report.rule_sets[k].switchover;
      const double t_star = so.defined ? so.at.threshold : std::nan("");
      const DoubleBatch batch = data.read(b, rs.columns);
      const auto& metric = batch.values[static_cast<std::size_t>(rs.metric_slot)];
      const auto& metric_valid = batch.validity[static_cast<std::size_t>(rs.metric_slot)];
      values.resize(rs.columns.size());
      t.num_rows = batch.rows;
      for (std::size_t i = 0; i < batch.rows; ++i) {
        const std::size_t row = row0 + i;
        const double m = metric_valid.empty() || metric_valid[i] ? metric[i] : std::nan("");
        if (k == 0) {
          t.columns[0].as<std::int64_t>().push_back(rows.ids[row]);
          t.columns[1].as<double>().push_back(m);
          t.columns[1].validity.push_back(std::isnan(m) ? 0 : 1);
          push_acceptable(t.columns[2], m, limit);
        }
        for (std::size_t s = 0; s < values.size(); ++s) values[s] = batch.values[s][i];
        const std::int32_t ff = rows.first_failing[row];
        t.columns[c0].as<std::uint8_t>().push_back((rows.flags[row] & kValid) != 0);
        t.columns[c0 + 1].as<std::uint8_t>().push_back((rows.flags[row] & kIncluded) != 0);
        push_acceptable(t.columns[c0 + 2], m, t_star);
        t.columns[c0 + 3].strings().push_back(
            ff >= 0 ? rs.requirements[static_cast<std::size_t>(ff)].label : "");
        t.columns[c0 + 3].validity.push_back(ff >= 0 ? 1 : 0);
        for (std::size_t q = 0; q < rs.requirements.size(); ++q) {
          const double margin = expr::margin(rs.requirements[q].condition, values);
          io::Column& col = t.columns[c0 + 4 + q];
          col.as<double>().push_back(margin);
          col.validity.push_back(std::isnan(margin) ? 0 : 1);
        }
      }
      c0 += 4 + rs.requirements.size();
    }
    row0 += t.num_rows;
    if (csv) {
      csv->write(t);
    } else {
      parquet->write(t);
    }
  }
  if (csv) {
    csv->close();
  } else {
    parquet->close();
  }
}

}  // namespace mountscreen::screen
