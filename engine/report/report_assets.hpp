// What is inlined into every report, generated at build time by embed_assets.cmake:
// the JavaScript libraries from the pinned npm packages, and the charts compiled from
// Vega-Lite to Vega (compile_charts.mjs).
#pragma once

#include <string_view>
#include <vector>

namespace mountscreen::report {

struct Asset {
  const char* name;  // e.g. "vega.min.js"
  const char* data;
  std::size_t size;
  [[nodiscard]] std::string_view text() const { return {data, size}; }
};

// In load order: vega, vega-embed.
const std::vector<Asset>& scripts();

// One asset: report_charts.json, {"histogram": VEGA_SPEC, "scatter": VEGA_SPEC} with
// "@name@" placeholders (chart_specs.mjs), no '<' in it.
const std::vector<Asset>& chart_templates();

}  // namespace mountscreen::report
