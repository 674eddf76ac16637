// The report's assets in a build configured with -DMOUNTSCREEN_BUILD_REPORT=OFF, which
// has no Node.js to compile the charts: every report stops with report-not-built
// before anything is written.
#include "engine/diag/diagnostic.hpp"
#include "engine/report/report_assets.hpp"

namespace mountscreen::report {
namespace {

[[noreturn]] void not_built() {
  Diagnostic d;
  d.code = "report-not-built";
  d.message = "this screen was built without the HTML report (MOUNTSCREEN_BUILD_REPORT=OFF)";
  d.hint =
      "leave out --report, or configure with -DMOUNTSCREEN_BUILD_REPORT=ON (needs Node.js and "
      "scripts/install-report-web.sh) and build again";
  throw InputError(d);
}

}  // namespace

const std::vector<Asset>& scripts() { not_built(); }
const std::vector<Asset>& chart_templates() { not_built(); }
const std::vector<Asset>& cloud_kernel() { not_built(); }

}  // namespace mountscreen::report
