// The Python module's arguments as the engine's inputs. Called with the GIL held.
#pragma once

#include <pybind11/pybind11.h>

#include <string>
#include <string_view>

#include <vector>

#include "engine/io/dataset.hpp"
#include "engine/model/setup.hpp"
#include "engine/screen/screening.hpp"

namespace mountscreen::python {

// A file argument that may instead be given as its text (a setup, a rule set).
// Exactly one of `path` and `text` is set; `name` labels the text in diagnostics.
struct SourceArgument {
  std::string path;
  std::string text;
  std::string name;
  [[nodiscard]] bool is_path() const { return !path.empty(); }
};

// An os.PathLike is a path; a str is a path when it holds no line break and ends in
// `extension` (".toml", ".req") or names an existing file, else it is the file's text
// (labelled `text_name` in diagnostics). TypeError for anything else.
SourceArgument source_argument(pybind11::handle value, std::string_view extension,
                               std::string_view text_name, std::string_view argument);

// A setup argument: as source_argument(".toml"), or a dict with the setup file's keys
// (nested dicts for tables, a list of dicts for [[mount]]; numbers, bools, strings, and
// lists or NumPy arrays of them), written out as TOML text labelled "<setup dict>" so
// that it is read exactly as a file with that content. TypeError for a value TOML
// cannot hold.
SourceArgument setup_argument(pybind11::handle value);

// The setup `source` names or holds, read as `screen` reads a setup file (InputError
// setup-* for a bad one). Needs no GIL.
Setup load_setup(const SourceArgument& source);

// A rule set argument (source_argument with ".req") as the engine's RuleSource; rule
// text is labelled `text_name`.
screen::RuleSource rule_argument(pybind11::handle value, std::string_view text_name,
                                 std::string_view argument);

// `sets`: None, or a mapping of "NAME" or "FILE:NAME" -> number, as `--set` takes them,
// assigned to `rules` as the CLI assigns them (screen::assign_settings). Needs the GIL.
void apply_sets(pybind11::handle sets, std::vector<screen::RuleSource>& rules);

// A dataset argument: a path (Parquet file or directory, CSV file), or columns in
// memory: a mapping of column name -> 1-D array-like, or a pandas DataFrame. In-memory
// float64 arrays that are contiguous are read in place (no copy); other numeric arrays
// (integers, bools, float32) are converted to float64 copies; others (str, object) are
// columns that are not numeric. The arrays are held until the DataArgument is
// destroyed: keep it alive as long as the dataset it opens.
struct DataArgument {
  std::string path;  // empty: columns in memory
  std::string name;  // what reports call the in-memory data
  std::vector<io::BorrowedColumn> columns;
  std::size_t rows = 0;
  std::vector<pybind11::object> arrays;  // owners of the columns' memory
  DataArgument() = default;
  DataArgument(DataArgument&&) = default;
  DataArgument& operator=(DataArgument&&) = default;
  DataArgument(const DataArgument&) = delete;
  DataArgument& operator=(const DataArgument&) = delete;
  ~DataArgument();  // releases the arrays with the GIL held

  // The dataset (no GIL needed): opened from `path`, or over the columns.
  [[nodiscard]] io::Dataset open(exec::Executor* executor, Diagnostics* warnings) const;
};
DataArgument data_argument(pybind11::handle value);

// A path argument (str or os.PathLike) as a string; TypeError otherwise.
std::string path_argument(pybind11::handle value, std::string_view argument);

}  // namespace mountscreen::python
