#include "engine/generate/generator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>

#include "engine/analysis/quantities.hpp"
#include "engine/sampling/design.hpp"

namespace mountscreen::generate {

namespace {

constexpr int kIdColumn = 0;

std::string units_json(const sampling::Design& design) {
  nlohmann::ordered_json units;
  units["id"] = "";
  for (const auto& p : design.parameters()) units[p.column] = p.unit;
  for (const auto& c : quantity::columns()) units[c.name] = c.unit;
  units["status"] = "";
  return units.dump();
}

std::string parameters_json(const sampling::Design& design) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const auto& p : design.parameters()) {
    arr.push_back({{"column", p.column}, {"unit", p.unit}, {"nominal", p.nominal}, {"lo", p.lo}, {"hi", p.hi}});
  }
  return arr.dump();
}

// One encoded chunk in flight between a worker and the writer: an entry of the ring.
struct InFlight {
  io::parquet::EncodedBatch batch;
  std::array<std::uint64_t, kStatusCount> by_status{};
  bool ready = false;
};

// Where chunk c lies: each row group of `group` rows is cut into `per_group` chunks
// of `rows` rows (the last of a group, and of the run, may be shorter).
struct ChunkLayout {
  std::uint64_t group = 0, per_group = 0, rows = 0, total = 0;

  ChunkLayout(std::uint64_t total_rows, std::uint64_t group_rows, std::uint64_t max_chunk)
      : group(std::max<std::uint64_t>(1, group_rows)), total(total_rows) {
    per_group = (group + std::max<std::uint64_t>(1, max_chunk) - 1) / std::max<std::uint64_t>(1, max_chunk);
    rows = (group + per_group - 1) / per_group;
  }
  [[nodiscard]] std::uint64_t count() const {
    const std::uint64_t rest = total % group;
    return total / group * per_group + (rest + rows - 1) / rows;
  }
  // Rows [first, last) of the slice (0-based) that chunk c covers.
  [[nodiscard]] std::pair<std::uint64_t, std::uint64_t> range(std::uint64_t c) const {
    const std::uint64_t group_start = c / per_group * group;
    const std::uint64_t first = group_start + c % per_group * rows;
    return {first, std::min({first + rows, group_start + group, total})};
  }
};

// A worker's table of one chunk, in the dataset schema's order: sized for each
// chunk by resize_chunk_table, which keeps the storage of the one before.
io::Table chunk_table(const std::vector<io::ColumnDescriptor>& schema) {
  return io::empty_table(schema);
}

void resize_chunk_table(io::Table& t, std::size_t rows) {
  t.num_rows = rows;
  for (auto& c : t.columns) {
    std::visit(
        [&](auto& v) {
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, io::StringVector>) {
            v.clear();  // refilled by push_back
          } else {
            v.resize(rows);
          }
        },
        c.values);
  }
}

}  // namespace

SamplingSpec with_overrides(SamplingSpec spec, const DesignOverrides& overrides) {
  const auto bad = [](std::string message, std::string hint) {
    Diagnostic d;
    d.code = "generate-bad-option";
    d.message = std::move(message);
    d.hint = std::move(hint);
    return InputError(std::move(d));
  };
  if (overrides.n) {
    if (*overrides.n == 0)
      throw bad("-n must be at least 1", "give the number of setups to sample");
    spec.n = *overrides.n;
  }
  if (overrides.seed) spec.seed = *overrides.seed;
  if (!overrides.method.empty()) {
    constexpr SamplingMethod kMethods[] = {SamplingMethod::mc, SamplingMethod::lhs,
                                           SamplingMethod::sobol};
    const auto it = std::find_if(std::begin(kMethods), std::end(kMethods), [&](SamplingMethod m) {
      return to_string(m) == overrides.method;
    });
    if (it == std::end(kMethods)) {
      throw bad(fmt::format("method '{}' is none of mc, lhs, sobol", overrides.method),
                "mc: Monte Carlo, lhs: Latin hypercube, sobol: Sobol points");
    }
    spec.method = *it;
  }
  return spec;
}

std::vector<io::ColumnDescriptor> dataset_schema(const Setup& setup, const SamplingSpec& spec) {
  const sampling::Design design(setup, spec);
  std::vector<io::ColumnDescriptor> schema;
  schema.push_back(io::make_descriptor("id", io::ValueType::int64, false));
  for (const auto& p : design.parameters()) schema.push_back(io::make_descriptor(p.column, io::ValueType::float64, false));
  for (const auto& c : quantity::columns()) schema.push_back(io::make_descriptor(c.name, io::ValueType::float64, false));
  schema.push_back(io::make_descriptor("status", io::ValueType::string, false));
  return schema;
}

Summary generate(const Setup& setup, const SamplingSpec& spec, const std::string& out_path,
                 const Options& options) {
  const auto start_time = std::chrono::steady_clock::now();
  const std::uint64_t begin = options.begin;
  const std::uint64_t end = options.end == 0 ? spec.n : options.end;
  if (!(begin < end && end <= spec.n)) {
    Diagnostic d;
    d.code = "generate-bad-range";
    d.message = fmt::format("rows [{}, {}) are not a non-empty part of the design's [0, {})", begin, end, spec.n);
    d.hint = "give --rows BEGIN:END with 0 <= BEGIN < END <= n";
    throw InputError(std::move(d));
  }

  const Model model(setup);
  const sampling::Design design(setup, spec);
  const std::vector<io::ColumnDescriptor> schema = dataset_schema(setup, spec);
  const std::size_t n_params = design.dimension();
  const std::size_t first_quantity = 1 + n_params;
  const std::size_t status_column = first_quantity + quantity::kCount;

  io::parquet::WriterOptions wopt;
  wopt.compression = options.compression;
  wopt.row_group_rows = options.row_group_rows;
  wopt.key_value_metadata = {
      {"mountscreen.version", options.program_version},
      {"mountscreen.setup_file", setup.source_name},
      {"mountscreen.setup", setup.source_text},
      {"mountscreen.method", std::string(to_string(spec.method))},
      {"mountscreen.seed", std::to_string(spec.seed)},
      {"mountscreen.n", std::to_string(spec.n)},
      {"mountscreen.rows", fmt::format("[{}, {})", begin, end)},
      {"mountscreen.parameters", parameters_json(design)},
      {"mountscreen.units", units_json(design)},
  };
  io::parquet::ParquetWriter writer(out_path, schema, wopt);

  const std::uint64_t total = end - begin;
  const ChunkLayout layout(total, options.row_group_rows, options.chunk_rows);
  const std::uint64_t n_chunks = layout.count();
  exec::Executor one_thread(1);
  exec::Executor& executor = options.executor != nullptr ? *options.executor : one_thread;
  const auto tasks = static_cast<std::size_t>(
      std::clamp<std::uint64_t>(static_cast<std::uint64_t>(executor.threads()), 1, n_chunks));
  const std::uint64_t ring_size = tasks * 2;

  // Every task analyses chunks in claim order and encodes each into its ring entry; the
  // task that makes the oldest unwritten chunk ready writes it and every ready one
  // after it, in order. No task is the writer, so the run needs no particular number
  // of threads to make progress: a task waiting for an entry waits for chunks that
  // running tasks hold.
  std::mutex mu;  // the ring's state below
  std::condition_variable cv_space;
  // Entry c % ring_size belongs to the task of chunk c from when c < chunks_written + ring_size
  // until it is ready, then to the writing task until chunks_written passes c.
  std::vector<InFlight> ring(ring_size);
  std::uint64_t next_chunk = 0;      // next chunk a task claims
  std::uint64_t chunks_written = 0;  // chunks written to the file
  bool abort = false;
  std::mutex write_mu;  // one task writes at a time

  std::vector<io::parquet::BatchEncoder> encoders;
  encoders.reserve(tasks);
  for (std::size_t t = 0; t < tasks; ++t) encoders.push_back(writer.encoder());

  Summary summary;
  summary.threads = static_cast<int>(tasks);
  // With write_mu held: writes the ready chunks from the oldest unwritten one on.
  const auto write_ready = [&] {
    for (;;) {
      InFlight* entry = nullptr;
      {
        const std::lock_guard lock(mu);
        InFlight& head = ring[chunks_written % ring_size];
        if (abort || chunks_written == n_chunks || !head.ready) return;
        entry = &head;
      }
      const std::size_t rows = entry->batch.num_rows;
      writer.append_and_recycle(entry->batch);  // no copy; the entry gets spare buffers
      summary.rows += rows;
      for (int s = 0; s < kStatusCount; ++s) summary.rows_by_status[s] += entry->by_status[s];
      {
        const std::lock_guard lock(mu);
        entry->ready = false;
        ++chunks_written;
      }
      cv_space.notify_all();
      if (options.progress) options.progress(summary.rows, total);
      if ((options.cancel != nullptr && options.cancel->load()) ||
          (options.executor != nullptr && options.executor->stop_requested()))
        throw Cancelled();
    }
  };

  const auto task = [&](std::size_t t) {
    try {
      io::parquet::BatchEncoder& encoder = encoders[t];
      sampling::Sampler sampler(design);
      auto ws = std::make_unique<AnalysisWorkspace>();
      std::vector<MountSI> mounts = model.mounts();
      std::vector<double> values(n_params);
      Analysis a;
      io::Table table = chunk_table(schema);
      std::vector<double*> param_cols(n_params), quantity_cols(quantity::kCount);
      for (;;) {
        std::uint64_t c;
        {
          const std::lock_guard lock(mu);
          if (abort || next_chunk >= n_chunks) return;
          c = next_chunk++;
        }
        const auto [from, to] = layout.range(c);
        const std::uint64_t first = begin + from;
        const std::size_t rows = static_cast<std::size_t>(to - from);
        resize_chunk_table(table, rows);
        auto& cols = table.columns;
        auto& ids = cols[kIdColumn].as<std::int64_t>();
        auto& status = cols[status_column].strings();
        for (std::size_t p = 0; p < n_params; ++p) param_cols[p] = cols[1 + p].as<double>().data();
        for (int q = 0; q < quantity::kCount; ++q) quantity_cols[q] = cols[first_quantity + q].as<double>().data();
        std::array<std::uint64_t, kStatusCount> by_status{};
        for (std::size_t r = 0; r < rows; ++r) {
          const std::uint64_t i = first + r;
          sampler.values(i, values);
          std::copy(model.mounts().begin(), model.mounts().end(), mounts.begin());
          sampler.apply(values, mounts);
          analyze(model, mounts, *ws, a);
          ids[r] = static_cast<std::int64_t>(i);
          for (std::size_t p = 0; p < n_params; ++p) param_cols[p][r] = values[p];
          for (int q = 0; q < quantity::kCount; ++q) quantity_cols[q][r] = a.values[q];
          status.push_back(to_string(a.status));
          ++by_status[static_cast<int>(a.status)];
        }
        InFlight& entry = ring[c % ring_size];
        {
          std::unique_lock lock(mu);
          cv_space.wait(lock, [&] { return abort || c < chunks_written + ring_size; });
          if (abort) return;
        }
        // The entry is this task's until it is marked ready (see `ring`).
        encoder.encode(table, entry.batch);
        entry.by_status = by_status;
        {
          const std::lock_guard lock(mu);
          entry.ready = true;
        }
        const std::lock_guard writing(write_mu);
        write_ready();
      }
    } catch (...) {
      {
        const std::lock_guard lock(mu);
        abort = true;
      }
      cv_space.notify_all();
      throw;  // the executor rethrows the first; the writer's destructor removes its temporary
    }
  };
  executor.parallel_for(tasks, task);
  writer.close();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return summary;
}

}  // namespace mountscreen::generate
