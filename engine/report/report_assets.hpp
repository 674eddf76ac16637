// What is inlined into every report, generated at build time by embed_assets.cmake:
// the JavaScript libraries from the pinned npm packages, the charts compiled from
// Vega-Lite to Vega (compile_charts.mjs) and the point cloud painter assembled from
// WebAssembly text (compile_kernel.mjs).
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

// One asset: cloud.wasm.b64, the WebAssembly module of cloud.wat in base64.
const std::vector<Asset>& cloud_kernel();

}  // namespace mountscreen::report
