#include "engine/screen/request.hpp"

#include <fmt/format.h>

namespace mountscreen::screen {

std::vector<const expr::RuleSet*> Result::set_pointers() const {
  std::vector<const expr::RuleSet*> out;
  for (const auto& s : sets) out.push_back(&s);
  return out;
}

Result run(const Request& request, const io::Dataset& data) {
  if (request.rules.empty()) {
    Diagnostic d;
    d.code = "no-rules";
    d.message = "no rule file to screen with";
    d.hint = "give one rule file (screen) or several (compare)";
    throw InputError(d);
  }
  Result out;
  for (const RuleSource& r : request.rules) out.sets.push_back(load_rules(r, data));
  if (request.limit_from) out.reference = load_rules(*request.limit_from, data);
  const expr::RuleSet& first = out.sets.front();
  for (const auto& s : out.sets) {
    if (s.metric != first.metric) {
      Diagnostic d;
      d.code = "metric-mismatch";
      d.span.file = s.path;
      d.message =
          fmt::format("{} uses metric {}, {} uses {}", s.path, s.metric, first.path, first.metric);
      d.hint = "rule sets compared together must share one metric";
      throw InputError(d);
    }
  }
  LimitSpec limit;
  limit.value = request.limit;
  limit.reference = out.reference ? &*out.reference : nullptr;
  limit.percentile = request.percentile;
  ScreenOptions options;
  options.keep_rows = request.keep_rows;
  options.per_row_detail = request.per_row_detail;
  options.executor = request.executor;
  out.run = run_screen(out.set_pointers(), data, limit, options);
  return out;
}

}  // namespace mountscreen::screen
