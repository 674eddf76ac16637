#pragma once
// The valid rows of a column in the order of its values, for rank's order statistics
// and Spearman ranks: a stable LSD radix sort on (float key << 32 | row), then each run
// of equal float keys ordered by the exact double. Rounding to float is monotone, so
// this is the order std::sort gives on the doubles (with -0.0 == +0.0; the order among
// equal doubles is unspecified, as with std::sort).

#include <cstdint>
#include <vector>

#include "engine/discover/table.hpp"

namespace mountscreen::discover {

// Rows i (mask empty or mask[i] != 0, v[i] and other[i] not NaN) in ascending v[i] into
// `order`. `keys` ends holding the sorted radix keys, one per entry of `order`, of which
// only the float key (key >> 32) is meaningful: equal doubles have equal float keys, so
// runs of ties are found from them without reading v except where two keys tie. `scratch`: reused between calls. v, other and
// mask have one entry per row (mask may be empty); fewer than 2^32 rows.
void sort_rows(const std::vector<double>& v, const std::vector<double>& other, const RowMask& mask,
               std::vector<std::uint64_t>& keys, std::vector<std::uint64_t>& scratch,
               std::vector<std::uint32_t>& order);

}  // namespace mountscreen::discover
