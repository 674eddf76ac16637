// Dataset generation: sample a design of experiments around a setup, analyse every
// point, and stream one row per setup to a Parquet file.
//
// Work: each row group is cut into equal chunks of at most `chunk_rows` rows. One task
// per executor thread analyses a chunk into its own reusable table and encodes and
// compresses it there (io::parquet::BatchEncoder); whichever task completes the oldest
// unwritten chunk concatenates the ready chunks into row groups and writes them, so
// the executor's threads are all cores of analysis.
//
// Determinism: row i depends only on (setup, method, seed, i), and chunk and row
// group boundaries only on (begin, end, row_group_rows, chunk_rows). The writer
// consumes the chunks in index order, so the file is byte-identical for any thread
// count, and the rows of a slice [b, e) are exactly rows b..e-1 of the whole design
// (the bytes differ: pages end at chunk boundaries).
//
// Memory: one chunk of values per task, at most `2 * tasks` encoded chunks in
// flight and one row group of encoded pages in the writer; it does not grow with n.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/analysis/analysis.hpp"
#include "engine/exec/executor.hpp"
#include "engine/io/parquet/writer.hpp"
#include "engine/model/setup.hpp"

namespace mountscreen::generate {

struct Options {
  std::uint64_t begin = 0;           // first design index written
  std::uint64_t end = 0;             // one past the last (0: the design's n)
  exec::Executor* executor = nullptr;  // the tasks' threads (not owned; null: the caller's only)
  // Most rows a worker analyses and encodes at a time: one data page per column.
  // 4 Ki rows make 32 kB pages, large enough for zstd and for readers' per-page
  // costs, and keep a chunk of ~300 double columns near 10 MB.
  std::size_t chunk_rows = 4096;
  // A row group of ~300 double columns holds ~2.3 kB per row compressed: 32 Ki rows
  // keep the writer's buffer near 75 MB.
  std::size_t row_group_rows = 32 * 1024;
  io::parquet::Compression compression = io::parquet::Compression::zstd;
  std::string program_version;       // recorded in the file's metadata
  // Called after each chunk is written (rows done, total), in order, one call at a
  // time, on whichever of the run's threads wrote it.
  std::function<void(std::uint64_t, std::uint64_t)> progress;
  // Polled between chunks, as the executor's stop request is: when it becomes true the
  // run stops and no file is left.
  const std::atomic<bool>* cancel = nullptr;
};

struct Summary {
  std::uint64_t rows = 0;
  std::array<std::uint64_t, kStatusCount> rows_by_status{};
  double seconds = 0.0;
  int threads = 1;
};

// Thrown when `cancel` or the executor's stop request stopped the run (the output file
// is not created): the executor's own exception, whichever of the two stopped it.
using Cancelled = exec::Cancelled;

// What a caller changes of a setup's [sampling] design (`screen generate -n, --seed,
// --method`, mountscreen.generate's arguments); unset: as the setup says.
struct DesignOverrides {
  std::optional<std::uint64_t> n;
  std::optional<std::uint64_t> seed;
  std::string method;  // "mc", "lhs", "sobol"; empty: the setup's
};

// `spec` with `overrides` applied. InputError generate-bad-option for n = 0 or a method
// that is none of mc, lhs, sobol.
SamplingSpec with_overrides(SamplingSpec spec, const DesignOverrides& overrides);

// The dataset schema for a setup: id, the varied parameters, the quantities, status.
std::vector<io::ColumnDescriptor> dataset_schema(const Setup& setup, const SamplingSpec& spec);

// Writes the rows [begin, end) of the design `spec` of `setup` to `out_path`.
// `setup` must be valid. Throws InputError for an empty or out-of-range slice.
Summary generate(const Setup& setup, const SamplingSpec& spec, const std::string& out_path,
                 const Options& options);

}  // namespace mountscreen::generate
