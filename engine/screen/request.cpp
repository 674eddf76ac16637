#include "engine/screen/request.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <set>

#include "grammar/parser.hpp"

namespace mountscreen::screen {

namespace {

// The names of the params a rule file declares; none when it does not parse (loading
// it reports why).
std::set<std::string> declared_params(const RuleSource& source) {
  std::set<std::string> out;
  const grammar::ParseResult parsed = parse_rules(source);
  for (const auto& st : parsed.file.statements) {
    if (st.kind == grammar::StatementKind::param) out.insert(st.name);
  }
  return out;
}

// The index in `rules` of the rule file `name` designates.
std::size_t file_named(const std::string& name, const std::vector<RuleSource>& rules,
                       const std::string& written) {
  std::vector<std::size_t> hits;
  std::vector<std::string> files;
  for (std::size_t i = 0; i < rules.size(); ++i) {
    const std::filesystem::path p(rules[i].path);
    if (rules[i].path == name || p.filename() == name || p.stem() == name) hits.push_back(i);
    files.push_back(rules[i].path);
  }
  if (hits.size() == 1) return hits.front();
  Diagnostic d;
  d.code = "bad-set";
  d.message = hits.empty()
                  ? fmt::format("--set '{}': '{}' is none of the rule files", written, name)
                  : fmt::format("--set '{}': '{}' names {} rule files", written, name, hits.size());
  d.hint = fmt::format("name the file as given: {}", fmt::join(files, ", "));
  throw InputError(d);
}

}  // namespace

std::vector<std::map<std::string, double>> assign_settings(
    const std::vector<ParamSetting>& settings, const std::vector<RuleSource>& rules) {
  std::vector<std::map<std::string, double>> plain(rules.size()), qualified(rules.size());
  std::vector<std::set<std::string>> declared;
  if (!settings.empty()) {
    for (const auto& r : rules) declared.push_back(declared_params(r));
  }
  for (const ParamSetting& s : settings) {
    if (!s.file.empty()) {
      qualified[file_named(s.file, rules, s.written)][s.name] = s.value;
      continue;
    }
    bool any = false;
    for (std::size_t i = 0; i < rules.size(); ++i) {
      if (declared[i].count(s.name)) {
        plain[i][s.name] = s.value;
        any = true;
      }
    }
    if (!any) {
      for (auto& p : plain) p[s.name] = s.value;
    }
  }
  for (std::size_t i = 0; i < rules.size(); ++i) {
    for (const auto& [k, v] : qualified[i]) plain[i][k] = v;
  }
  return plain;
}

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
  const auto load = [&] {
    for (const RuleSource& r : request.rules) out.sets.push_back(load_rules(r, data));
    if (request.limit_from) out.reference = load_rules(*request.limit_from, data);
    const expr::RuleSet& first = out.sets.front();
    for (const auto& s : out.sets) {
      if (s.metric != first.metric) {
        Diagnostic d;
        d.code = "metric-mismatch";
        d.span.file = s.path;
        d.message = fmt::format("{} uses metric {}, {} uses {}", s.path, s.metric, first.path,
                                first.metric);
        d.hint = "rule sets compared together must share one metric";
        throw InputError(d);
      }
    }
  };
  // A rule file that does not load fails on every rank alike: settled, printed once.
  if (request.reducer != nullptr) {
    request.reducer->settled(load);
  } else {
    load();
  }
  LimitSpec limit;
  limit.value = request.limit;
  limit.reference = out.reference ? &*out.reference : nullptr;
  limit.percentile = request.percentile;
  ScreenOptions options;
  options.keep_rows = request.keep_rows;
  options.per_row_detail = request.per_row_detail;
  options.executor = request.executor;
  options.reducer = request.reducer;
  out.run = run_screen(out.set_pointers(), data, limit, options);
  return out;
}

}  // namespace mountscreen::screen
