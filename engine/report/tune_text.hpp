// The text and JSON renderings of a tune result: what `screen tune` prints.
#pragma once

#include <string>

#include "engine/screen/tune.hpp"

namespace mountscreen::report {

std::string render_text(const screen::TuneResult& r);
// {"param", "method", "best": point, "scan": [point...]}, a point holding `params`,
// `interval` [lo, hi] (null for an infinite end), `included`, `limit` {value, RPI,
// source}, `RPI` and `achieved`.
std::string render_json(const screen::TuneResult& r);

}  // namespace mountscreen::report
