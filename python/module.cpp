// mountscreen._mountscreen: the engine's entry points for Python (docs/python.md).
// Each call converts its arguments with the GIL held, releases the GIL while the
// engine works, on an executor of its own (exec::Executor, `threads`: 0 or None = the
// CPUs this process may use), and converts the result back.
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "engine/analysis/analysis.hpp"
#include "engine/exec/executor.hpp"
#include "engine/generate/generator.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/io/csv/csv_reader.hpp"
#include "engine/io/parquet/reader.hpp"
#include "engine/io/table_output.hpp"
#include "python/arguments.hpp"
#include "python/arrays.hpp"
#include "python/errors.hpp"
#include "python/interrupt.hpp"
#include "python/screening.hpp"
#include "python/temporary_directory.hpp"

namespace mountscreen::python {

namespace py = pybind11;

namespace {

int thread_count(std::optional<int> threads) { return threads.value_or(0); }

py::dict analyze_setup(py::handle setup_arg) {
  const SourceArgument source = setup_argument(setup_arg);
  std::optional<Setup> setup;
  Analysis a;
  {
    py::gil_scoped_release release;
    setup.emplace(load_setup(source));
    a = analyze(Model(*setup));
  }
  warn(setup->warnings, setup->source_text);
  py::dict out;
  const auto& columns = quantity::columns();
  for (int i = 0; i < quantity::kCount; ++i) out[py::str(columns[i].name)] = a.values[i];
  out["status"] = std::string(to_string(a.status));
  return out;
}

// Every row group of the columns `picked` of `reader` as one table.
io::Table read_all(const io::parquet::ParquetReader& reader,
                   const std::vector<std::size_t>& picked) {
  std::vector<io::Table> groups;
  reader.read_row_groups(0, reader.num_row_groups(), picked, groups);
  if (groups.empty()) return io::empty_table(io::project(reader.schema(), picked));
  io::Table out = std::move(groups[0]);
  for (std::size_t g = 1; g < groups.size(); ++g) {
    for (std::size_t c = 0; c < out.columns.size(); ++c)
      io::append_rows(out.columns[c], groups[g].columns[c]);
    out.num_rows += groups[g].num_rows;
    groups[g] = io::Table();  // free it as soon as it is copied
  }
  return out;
}

[[noreturn]] void bad_generate(std::string message, std::string hint) {
  throw_input_error("generate-bad-option", std::move(message), std::move(hint));
}

// `screen generate`'s --compression, as a keyword argument.
io::parquet::Compression compression_argument(const std::string& name) {
  if (name == "zstd") return io::parquet::Compression::zstd;
  if (name == "snappy") return io::parquet::Compression::snappy;
  if (name == "none") return io::parquet::Compression::none;
  bad_generate(fmt::format("compression '{}' is not zstd, snappy or none", name),
               "compression=\"zstd\" (the default), \"snappy\" or \"none\"");
}

py::object generate_dataset(py::handle setup_arg, std::optional<std::uint64_t> n,
                            std::optional<std::uint64_t> seed, std::optional<std::string> method,
                            std::optional<int> threads, py::object out,
                            const std::string& compression, std::int64_t row_group_size) {
  const SourceArgument source = setup_argument(setup_arg);
  const std::string out_path = out.is_none() ? std::string() : path_argument(out, "out");
  const io::parquet::Compression codec = compression_argument(compression);
  if (row_group_size < 1) {
    bad_generate(fmt::format("row_group_size {} is not a positive number of rows", row_group_size),
                 "e.g. row_group_size=32768 (the default)");
  }
  std::optional<Setup> setup;
  generate::Summary summary;
  std::optional<io::Table> table;
  exec::Executor executor(thread_count(threads));
  run_interruptible(executor, [&] {
    setup.emplace(load_setup(source));
    const SamplingSpec spec =
        generate::with_overrides(setup->sampling, {n, seed, method.value_or(std::string())});
    generate::Options g;
    g.end = spec.n;
    g.executor = &executor;
    g.program_version = MOUNTSCREEN_VERSION;
    g.row_group_rows = static_cast<std::size_t>(row_group_size);
    g.compression = codec;
    if (!out_path.empty()) {
      // As `screen generate -o OUT` writes it: the same bytes for the same setup file.
      const bool csv = io::table_format(out_path, "out") == io::TableFormat::csv;
      const std::string dataset =
          csv ? io::intermediate_path(out_path, "generated.parquet") : out_path;
      summary = generate::generate(*setup, spec, dataset, g);
      if (csv) io::copy_parquet_as_csv(dataset, out_path);
    } else {
      // Arrays: generated into a temporary file (uncompressed) and read back.
      const TemporaryDirectory dir;
      const std::string dataset = dir.file("generated.parquet");
      g.compression = io::parquet::Compression::none;
      summary = generate::generate(*setup, spec, dataset, g);
      io::parquet::ReaderOptions ro;
      ro.executor = &executor;
      const auto reader = io::parquet::ParquetReader::open(dataset, ro);
      table.emplace(read_all(reader, io::pick_columns({}, reader.schema(), dataset, "columns")));
    }
  });
  warn(setup->warnings, setup->source_text);
  if (table) return table_to_python(std::move(*table));
  py::dict status;
  for (int st = 0; st < kStatusCount; ++st) {
    status[py::str(std::string(to_string(static_cast<Status>(st))))] = summary.rows_by_status[st];
  }
  py::dict result;
  result["path"] = out_path;
  result["rows"] = summary.rows;
  result["rows_by_status"] = status;
  result["seconds"] = summary.seconds;
  result["threads"] = summary.threads;
  return result;
}

py::dict read_table(py::handle path_arg, std::optional<std::vector<std::string>> columns,
                    std::optional<int> threads) {
  const std::string path = path_argument(path_arg, "path");
  const std::vector<std::string> names = columns.value_or(std::vector<std::string>{});
  Diagnostics warnings;
  io::Table table;
  {
    py::gil_scoped_release release;
    if (io::csv::looks_like_csv(path)) {
      io::csv::CsvOptions options;
      options.warnings = &warnings;
      io::Table all = io::csv::read_csv(path, options);
      const std::vector<std::size_t> picked =
          io::pick_columns(names, all.schema(), path, "columns");
      table = io::project(std::move(all), picked);
    } else {
      exec::Executor executor(thread_count(threads));
      io::parquet::ReaderOptions ro;
      ro.executor = &executor;
      const auto reader = io::parquet::ParquetReader::open(path, ro);
      std::vector<std::size_t> picked = io::pick_columns(names, reader.schema(), path, "columns");
      if (names.empty()) {  // every column this reader can read (docs/parquet.md)
        std::erase_if(picked, [&](std::size_t c) {
          return reader.schema()[c].value_type == io::ValueType::unsupported;
        });
      }
      table = read_all(reader, picked);
    }
  }
  warn(warnings);
  return table_to_python(std::move(table));
}

void write_table(py::handle path_arg, py::handle columns, std::optional<int> threads) {
  const std::string path = path_argument(path_arg, "path");
  const io::Table table = table_from_python(columns);
  py::gil_scoped_release release;
  const io::TableFormat format = io::table_format(path, "path");
  exec::Executor executor(thread_count(threads));
  io::parquet::WriterOptions w;
  w.executor = &executor;
  io::TableOutput out(path, format, table.schema(), w);
  out.write(table);
  out.close();
}

}  // namespace

}  // namespace mountscreen::python

PYBIND11_MODULE(_mountscreen, m) {
  namespace py = pybind11;
  using namespace mountscreen::python;
  m.doc() = "The mountscreen engine (docs/python.md); use the package `mountscreen`.";
  m.attr("__version__") = MOUNTSCREEN_VERSION;
  register_errors(m);
  register_screening(m);
  m.def("analyze", &analyze_setup, py::arg("setup"),
        "Modal analysis of one setup (a path, TOML text or a dict with the setup file's keys): "
        "a dict of the `screen analyze --json` keys, NaN where it writes null.");
  m.def("generate", &generate_dataset, py::arg("setup"), py::kw_only(), py::arg("n") = py::none(),
        py::arg("seed") = py::none(), py::arg("method") = py::none(),
        py::arg("threads") = py::none(), py::arg("out") = py::none(),
        py::arg("compression") = "zstd", py::arg("row_group_size") = 32 * 1024,
        "Samples the setup's design and analyses every point: a dict of column -> NumPy array, "
        "or, with out=, the file `screen generate -o OUT` writes (same bytes; compression= and "
        "row_group_size= as its --compression and --row-group-size) and a summary dict.");
  m.def("_read", &read_table, py::arg("path"), py::arg("columns") = py::none(),
        py::arg("threads") = py::none());
  m.def("write", &write_table, py::arg("path"), py::arg("columns"), py::kw_only(),
        py::arg("threads") = py::none(),
        "Writes a mapping of column name -> array to a .parquet or .csv file (atomically).");
}
