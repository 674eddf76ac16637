// The Python module's arguments as the engine's inputs. Called with the GIL held.
#pragma once

#include <pybind11/pybind11.h>

#include <string>
#include <string_view>

#include "engine/model/setup.hpp"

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

// A path argument (str or os.PathLike) as a string; TypeError otherwise.
std::string path_argument(pybind11::handle value, std::string_view argument);

}  // namespace mountscreen::python
