// A figure in the JSON the reports write: NaN and the infinities (an undefined RPI, an
// open end of an interval) are null, as JSON has no number for them.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>

namespace mountscreen::report {

inline nlohmann::ordered_json json_number(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

}  // namespace mountscreen::report
