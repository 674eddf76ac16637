// A partitioned dataset (engine/io/manifest.hpp): the rows [begin, end) of a design
// cut into K parts of contiguous rows (dist::part_range), part k written by rank
// k mod P of the run's Reducer to OUT/part-kkkkk.parquet through generate(), then
// OUT/manifest.json written last by rank 0. Row i is the same in every part layout
// (generator.hpp: row i depends only on the setup, the design and i), so the parts'
// union is, row for row, the file one process writes, whatever K and P.
//
// Order of a run, every step settled across ranks (dist::Reducer::settle): OUT/ is
// created and its old manifest removed (rank 0), so a directory being rewritten is
// never taken for a complete dataset; every rank writes its parts, each atomically;
// rank 0 removes the part files of an earlier run that the new layout has not (names
// part-*.parquet beyond K) and writes the manifest. A rank that fails announces it;
// the others stop after their current chunk, every rank throws the failing rank's
// error, the parts written stay and no manifest is written.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/dist/reducer.hpp"
#include "engine/generate/generator.hpp"

namespace mountscreen::generate {

struct PartsOptions {
  std::uint64_t parts = 0;  // K; 0: one per rank
  // Provenance recorded in the manifest beside setup, method, seed and n.
  std::vector<std::pair<std::string, std::string>> provenance;
};

struct PartsSummary {
  Summary total;            // over every rank: rows, rows_by_status; seconds of the slowest rank
  std::uint64_t parts = 0;  // K
  std::uint64_t local_parts = 0;  // written by this rank
};

// Writes the partitioned dataset of rows [options.begin, options.end) to `dir`.
// `options.progress` is called on rank 0 only, over the rows of rank 0's parts.
// Collective over `reducer`. Throws InputError (generate-bad-parts) for more parts
// than rows, and as generate().
PartsSummary generate_parts(const Setup& setup, const SamplingSpec& spec, const std::string& dir,
                            const Options& options, const PartsOptions& parts,
                            dist::Reducer& reducer);

}  // namespace mountscreen::generate
