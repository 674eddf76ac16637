#include "engine/report/explain_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "engine/expr/reference.hpp"
#include "engine/io/table_output.hpp"

namespace mountscreen::report {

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

// The explain table's columns for `sets`.
std::vector<io::ColumnDescriptor> explain_schema(const std::vector<const expr::RuleSet*>& sets) {
  const expr::RuleSet& first = *sets.front();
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
  return schema;
}

// Hands the explain table's rows to `sink` one batch of `data` at a time.
void explain_batches(const std::vector<const expr::RuleSet*>& sets, const screen::ScreenRun& run,
                     const io::Dataset& data, const std::vector<io::ColumnDescriptor>& schema,
                     const std::function<void(const io::Table&)>& sink) {
  const double limit = run.report.limit;
  std::size_t row0 = 0;
  std::vector<double> values;
  for (std::size_t b = 0; b < data.num_batches(); ++b) {
    io::Table t = io::empty_table(schema);
    std::size_t c0 = 3;  // the first column of the current rule set's group
    for (std::size_t k = 0; k < sets.size(); ++k) {
      const expr::RuleSet& rs = *sets[k];
      const screen::RuleSetRows& rows = run.rows[k];
      const screen::Switchover& so = run.report.rule_sets[k].switchover;
      const double t_star = so.defined ? so.at.threshold : std::nan("");
      const io::DoubleBatch batch = data.read(b, rs.columns);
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
        t.columns[c0].as<std::uint8_t>().push_back((rows.flags[row] & screen::kValid) != 0);
        t.columns[c0 + 1].as<std::uint8_t>().push_back((rows.flags[row] & screen::kIncluded) != 0);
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
    sink(t);
  }
}

}  // namespace

void write_explain(const std::string& path, const std::vector<const expr::RuleSet*>& sets,
                   const screen::ScreenRun& run, const io::Dataset& data) {
  const std::vector<io::ColumnDescriptor> schema = explain_schema(sets);
  io::TableOutput out(
      path, io::csv::is_csv_path(path) ? io::TableFormat::csv : io::TableFormat::parquet, schema);
  explain_batches(sets, run, data, schema, [&](const io::Table& t) { out.write(t); });
  out.close();
}

io::Table explain_table(const std::vector<const expr::RuleSet*>& sets, const screen::ScreenRun& run,
                        const io::Dataset& data) {
  const std::vector<io::ColumnDescriptor> schema = explain_schema(sets);
  io::Table out = io::empty_table(schema);
  explain_batches(sets, run, data, schema, [&](const io::Table& t) {
    for (std::size_t c = 0; c < t.columns.size(); ++c)
      io::append_rows(out.columns[c], t.columns[c]);
    out.num_rows += t.num_rows;
  });
  return out;
}

}  // namespace mountscreen::report
