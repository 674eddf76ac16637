#include "engine/screen/evaluation.hpp"

#include "engine/screen/scan_pipeline.hpp"

namespace mountscreen::screen {

std::vector<RuleSetRows> evaluate(const std::vector<const expr::RuleSet*>& rule_sets,
                                  const io::Dataset& data, const EvaluateOptions& options) {
  return ScanPipeline(rule_sets, data, options).run();
}

}  // namespace mountscreen::screen
