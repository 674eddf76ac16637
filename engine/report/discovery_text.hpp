// The text and JSON renderings of `screen rank` and `screen suggest` (docs/discovery.md).
#pragma once

#include <cstddef>
#include <string>

#include "engine/discover/rank.hpp"
#include "engine/discover/suggest.hpp"

namespace mountscreen::report {

// The first `top` entries of the ranking.
std::string render_text(const discover::RankResult& r, std::size_t top);
std::string render_json(const discover::RankResult& r, std::size_t top);
std::string render_text(const discover::SuggestResult& r);
std::string render_json(const discover::SuggestResult& r);

}  // namespace mountscreen::report
