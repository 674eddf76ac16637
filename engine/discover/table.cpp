#include "engine/discover/table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>

#include "engine/diag/diagnostic.hpp"

namespace mountscreen::discover {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string metadata_value(const io::Dataset& data, const std::string& key) {
  for (const auto& [k, v] : data.metadata()) {
    if (k == key) return v;
  }
  return {};
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
}  // namespace

[[noreturn]] void bad_input(const std::string& code, std::string message, std::string hint) {
  throw_input_error(code, std::move(message), std::move(hint));
}

std::vector<std::string> candidate_columns(const io::Dataset& data, const std::string& metric,
                                           bool params) {
  std::vector<std::string> skip = {metric, "id", "status"};
  if (!params) {
    const std::string json = metadata_value(data, "mountscreen.parameters");
    if (!json.empty()) {
      const auto j = nlohmann::json::parse(json, nullptr, false);
      if (j.is_array()) {
        for (const auto& p : j) {
          if (p.contains("column") && p["column"].is_string()) skip.push_back(p["column"]);
        }
      }
    }
  }
  std::vector<std::string> out;
  for (const auto& c : data.columns()) {
    if (c.numeric && std::find(skip.begin(), skip.end(), c.name) == skip.end())
      out.push_back(c.name);
  }
  if (out.empty()) {
    Diagnostic d;
    d.code = "discover-no-column";
    d.span.file = data.path();
    d.message = fmt::format("{} has no numeric column to search besides {}, id and status{}",
                            data.path(), metric, params ? "" : " (and the varied parameters)");
    d.hint = params ? "the dataset needs at least one numeric quantity column"
                    : "add --params to search the varied mount parameters too";
    throw InputError(std::move(d));
  }
  return out;
}

std::string column_unit(const io::Dataset& data, const std::string& column) {
  const std::string json = metadata_value(data, "mountscreen.units");
  if (json.empty()) return {};
  const auto j = nlohmann::json::parse(json, nullptr, false);
  if (!j.is_object() || !j.contains(column) || !j[column].is_string()) return {};
  return j[column].get<std::string>();
}

const std::vector<double>& Table::column(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) throw std::logic_error("discover::Table: column not read: " + name);
  return values[static_cast<std::size_t>(it - names.begin())];
}

void read_columns(const io::Dataset& data, const std::vector<std::string>& names,
                  std::vector<std::vector<double>>& out) {
  const auto rows = static_cast<std::size_t>(data.num_rows());
  out.resize(names.size());
  for (auto& v : out) v.assign(rows, kNaN);
  std::vector<std::size_t> begin(data.num_batches() + 1, 0);
  for (std::size_t b = 0; b < data.num_batches(); ++b) begin[b + 1] = begin[b] + data.batch_rows(b);
  for (std::size_t b = 0; b < data.num_batches(); ++b) {
    const io::DoubleBatch batch = data.read(b, names);
    for (std::size_t k = 0; k < names.size(); ++k) {
      double* dst = out[k].data() + begin[b];
      const auto& v = batch.values[k];
      const auto& ok = batch.validity[k];
      for (std::size_t i = 0; i < batch.rows; ++i) dst[i] = ok.empty() || ok[i] ? v[i] : kNaN;
    }
  }
}

Table read_table(const io::Dataset& data, const std::string& metric,
                 const std::vector<std::string>& names) {
  Table t;
  t.rows = data.num_rows();
  t.names = names;
  std::vector<std::string> all = {metric};
  const bool has_id = data.has_column("id");
  if (has_id) all.push_back("id");
  all.insert(all.end(), names.begin(), names.end());
  std::vector<std::vector<double>> cols;
  read_columns(data, all, cols);
  t.metric = std::move(cols[0]);
  t.ids.resize(static_cast<std::size_t>(t.rows));
  for (std::size_t i = 0; i < t.ids.size(); ++i) {
    t.ids[i] = has_id && !std::isnan(cols[1][i]) ? static_cast<std::int64_t>(cols[1][i])
                                                 : static_cast<std::int64_t>(i);
  }
  const std::size_t first = has_id ? 2 : 1;
  for (std::size_t k = first; k < cols.size(); ++k) t.values.push_back(std::move(cols[k]));
  return t;
}

double id_uniform(std::int64_t id, std::uint64_t seed) {
  const std::uint64_t h = splitmix64(static_cast<std::uint64_t>(id) ^ splitmix64(seed));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

bool in_check_part(std::int64_t id, double holdout, std::uint64_t seed) {
  return id_uniform(id, seed) < holdout;
}

Scorer::Scorer(const std::vector<double>& metric) {
  rows_.n_rows = metric.size();
  rows_.metric.assign(metric.begin(), metric.end());
  rows_.flags.resize(metric.size());
}

Figures Scorer::score(double limit) const {
  Figures f;
  f.counts = screen::count(rows_);
  f.switch_over = screen::switchover(rows_);
  if (!std::isnan(limit)) f.limit = screen::at_threshold(rows_, limit);
  return f;
}

void parallel_for(std::size_t n, exec::Executor* executor,
                  const std::function<void(std::size_t)>& fn) {
  if (executor != nullptr) {
    executor->parallel_for(n, fn);
    return;
  }
  for (std::size_t i = 0; i < n; ++i) fn(i);
}

}  // namespace mountscreen::discover

#include "engine/screen/screening.hpp"

namespace mountscreen::discover {

void check_inclusion(std::int64_t n, std::int64_t valid, const std::string& source) {
  if (valid <= 0) {
    bad_input("discover-no-valid-row",
              "every row of the dataset is invalid (metric or quantities NaN/NULL)",
              "check the dataset's status column: `screen inspect DATA`");
  }
  if (n < 1 || n > valid - 1) {
    bad_input("discover-inclusion",
              fmt::format("the inclusion {} ({}) is outside [1, {}] (the valid rows - 1)", n,
                          source, valid - 1),
              "give --included N with 1 <= N < valid rows, --fraction F in (0, 1), or "
              "--match-included REF.req");
  }
}

Target resolve_target(const io::Dataset& data, const Inclusion& inclusion, const LimitChoice& limit,
                      const std::string& metric) {
  Target t;
  t.metric = metric;
  const int given = (inclusion.included ? 1 : 0) + (inclusion.fraction ? 1 : 0) +
                    (inclusion.reference.empty() ? 0 : 1);
  if (given != 1) {
    bad_input("discover-inclusion", "give exactly one inclusion",
              "--match-included REF.req, --included N or --fraction F");
  }
  std::optional<expr::RuleSet> ref, limit_ref;
  std::vector<const expr::RuleSet*> sets;
  if (!inclusion.reference.empty()) {
    ref = screen::load_rules(inclusion.reference, data);
    t.metric = ref->metric;
    sets.push_back(&*ref);
  }
  if (!limit.from.empty()) {
    limit_ref = screen::load_rules(limit.from, data);
    sets.push_back(&*limit_ref);
  }
  if (!data.has_column(t.metric)) {
    Diagnostic d;
    d.code = "discover-no-column";
    d.span.file = data.path();
    d.message = fmt::format("{} has no metric column {}", data.path(), t.metric);
    d.hint = "name the metric with --metric";
    throw InputError(std::move(d));
  }
  std::vector<screen::RuleSetRows> rows;
  if (!sets.empty()) rows = screen::evaluate(sets, data);
  // The metric's valid rows, for --fraction and the bounds on n.
  std::vector<std::vector<double>> m;
  read_columns(data, {t.metric}, m);
  std::int64_t valid = 0;
  for (const double v : m[0]) valid += std::isnan(v) ? 0 : 1;
  if (ref) {
    t.reference = inclusion.reference;
    t.reference_flags.assign(rows[0].flags.begin(), rows[0].flags.end());
    t.n = screen::count(rows[0]).included;
    t.n_source = fmt::format("as many as {} includes", inclusion.reference);
    valid = std::min(valid, screen::count(rows[0]).valid);
  } else if (inclusion.included) {
    t.n = *inclusion.included;
    t.n_source = "--included";
  } else {
    const double f = *inclusion.fraction;
    if (!(f > 0.0 && f < 1.0)) {
      bad_input("discover-inclusion", fmt::format("--fraction {} is outside (0, 1)", f),
                "e.g. --fraction 0.3: 30 % of the valid setups included");
    }
    t.n = static_cast<std::int64_t>(std::llround(f * static_cast<double>(valid)));
    t.n_source = fmt::format("{:g} of the {} valid setups", f, valid);
  }
  check_inclusion(t.n, valid, t.n_source);
  if (limit.value) {
    t.limit = *limit.value;
    t.limit_source = "given with --limit";
  } else if (limit_ref || ref) {
    const screen::RuleSetRows& r = limit_ref ? rows.back() : rows.front();
    t.limit = screen::included_percentile(r, limit.percentile);
    t.limit_reference = limit_ref ? limit.from : inclusion.reference;
    t.percentile = limit.percentile;
    t.limit_source =
        fmt::format("{:g}th percentile of {} over the setups {} includes", limit.percentile,
                    t.metric, limit_ref ? limit.from : inclusion.reference);
  }
  return t;
}

}  // namespace mountscreen::discover
