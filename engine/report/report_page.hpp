// Lays out the report page: static HTML for the header and tables (numbers carry
// data-key attributes named after the JSON report's keys, so tests can compare them),
// the chart model as inline JSON, the inlined Vega libraries and the page script that
// turns the model into Vega-Lite specifications.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/expr/bound.hpp"
#include "engine/screen/screening.hpp"

namespace mountscreen::report {

struct PageInput {
  std::string model;  // JSON (report.cpp)
  const screen::ScreenRun* run = nullptr;
  const std::vector<const expr::RuleSet*>* sets = nullptr;
  std::vector<std::pair<std::string, std::string>> metadata;
  std::string version;
  std::string generated_at;
  bool ranking = false;         // the model has a discovery ranking: a chart for it
  std::string discovery_html;   // the discovery section (suggest --report), before the charts
};

std::string render_page(const PageInput& in);

// Text escaped for HTML element content and attribute values.
std::string html_escape(std::string_view s);

}  // namespace mountscreen::report
