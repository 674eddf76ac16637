#include "python/arguments.hpp"

#include <fmt/format.h>
#include <pybind11/numpy.h>

#include <toml++/toml.h>
#include <filesystem>
#include <sstream>
#include <variant>

#include "engine/model/setup_file.hpp"
#include "engine/screen/request.hpp"

namespace mountscreen::python {

namespace py = pybind11;

namespace {

bool is_path_like(py::handle value) {
  return !py::isinstance<py::str>(value) && py::hasattr(value, "__fspath__");
}

std::string fspath(py::handle value) {
  return py::str(py::module_::import("os").attr("fspath")(value)).cast<std::string>();
}

// What a Python value stands for in TOML.
using TomlValue = std::variant<toml::table, toml::array, std::int64_t, double, bool, std::string>;

TomlValue to_toml(py::handle value, const std::string& where);

toml::table to_table(py::handle dict, const std::string& where) {
  toml::table table;
  for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(dict)) {
    if (!py::isinstance<py::str>(k)) {
      throw py::type_error(
          fmt::format("{}: the key {} is not a str", where, py::repr(k).cast<std::string>()));
    }
    const std::string key = k.cast<std::string>();
    std::visit([&](auto&& x) { table.insert_or_assign(key, std::move(x)); },
               to_toml(v, fmt::format("{}['{}']", where, key)));
  }
  return table;
}

TomlValue to_toml(py::handle value, const std::string& where) {
  if (py::isinstance<py::bool_>(value) ||
      std::string_view(Py_TYPE(value.ptr())->tp_name) == "numpy.bool_") {
    return value.cast<bool>();
  }
  if (py::isinstance<py::float_>(value)) return value.cast<double>();
  // Before the integer test: a NumPy array has __index__ too.
  const bool numpy_array = py::hasattr(value, "tolist") && py::hasattr(value, "ndim") &&
                           py::len(value.attr("shape")) > 0;
  if (!numpy_array && PyIndex_Check(value.ptr()) != 0) {
    return py::int_(py::reinterpret_borrow<py::object>(value)).cast<std::int64_t>();
  }
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::dict>(value)) return to_table(value, where);
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value) || numpy_array) {
    const py::object items =
        numpy_array ? value.attr("tolist")() : py::reinterpret_borrow<py::object>(value);
    toml::array array;
    std::size_t i = 0;
    for (const py::handle item : items) {
      std::visit([&](auto&& x) { array.push_back(std::move(x)); },
                 to_toml(item, fmt::format("{}[{}]", where, i++)));
    }
    return array;
  }
  if (PyNumber_Check(value.ptr()) != 0 &&
      py::hasattr(value, "__float__")) {  // NumPy float32 and kin
    return py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
  }
  throw py::type_error(
      fmt::format("{}: a {} is no value of a setup file (numbers, bools, strings, "
                  "lists and dicts are)",
                  where, py::type::of(value).attr("__name__").cast<std::string>()));
}

}  // namespace

std::string path_argument(py::handle value, std::string_view argument) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (is_path_like(value)) return fspath(value);
  throw py::type_error(fmt::format("{}: expected a path (str or os.PathLike), got {}", argument,
                                   py::type::of(value).attr("__name__").cast<std::string>()));
}

SourceArgument source_argument(py::handle value, std::string_view extension,
                               std::string_view text_name, std::string_view argument) {
  SourceArgument out;
  if (is_path_like(value)) {
    out.path = fspath(value);
    return out;
  }
  if (!py::isinstance<py::str>(value)) {
    throw py::type_error(fmt::format("{}: expected a path or the file's text (str), got {}",
                                     argument,
                                     py::type::of(value).attr("__name__").cast<std::string>()));
  }
  std::string s = value.cast<std::string>();
  std::error_code ec;
  const bool one_line = !s.empty() && s.find_first_of("\r\n") == std::string::npos;
  if (one_line && (s.ends_with(extension) || std::filesystem::is_regular_file(s, ec))) {
    out.path = std::move(s);
  } else {
    out.text = std::move(s);
    out.name = std::string(text_name);
  }
  return out;
}

Setup load_setup(const SourceArgument& source) {
  return source.is_path() ? load_setup_file(source.path) : parse_setup(source.text, source.name);
}

screen::RuleSource rule_argument(py::handle value, std::string_view text_name,
                                 std::string_view argument) {
  SourceArgument a = source_argument(value, ".req", text_name, argument);
  if (a.is_path()) return {std::move(a.path), std::nullopt, {}};
  return {std::move(a.name), std::move(a.text), {}};
}

void apply_sets(py::handle sets, std::vector<screen::RuleSource>& rules) {
  if (sets.is_none()) return;
  if (!py::hasattr(sets, "items")) {
    throw py::type_error("sets: expected a mapping of \"NAME\" or \"FILE:NAME\" -> number");
  }
  std::vector<screen::ParamSetting> settings;
  for (const py::handle kv : sets.attr("items")()) {
    const auto pair = py::reinterpret_borrow<py::tuple>(kv);
    const std::string key = py::str(pair[0]).cast<std::string>();
    const double value = py::float_(pair[1]).cast<double>();
    screen::ParamSetting s{{}, key, value, fmt::format("{}={}", key, value)};
    if (const auto colon = key.rfind(':'); colon != std::string::npos && colon > 0) {
      s.file = key.substr(0, colon);
      s.name = key.substr(colon + 1);
    }
    settings.push_back(std::move(s));
  }
  const auto overrides = screen::assign_settings(settings, rules);
  for (std::size_t i = 0; i < rules.size(); ++i) rules[i].overrides = overrides[i];
}

DataArgument::~DataArgument() {
  if (arrays.empty()) return;
  py::gil_scoped_acquire gil;
  arrays.clear();
}

io::Dataset DataArgument::open(exec::Executor* executor, Diagnostics* warnings) const {
  if (!path.empty()) return io::Dataset::open(path, executor, warnings);
  return io::Dataset::from_columns(name, columns, rows);
}

DataArgument data_argument(py::handle value) {
  DataArgument out;
  if (py::isinstance<py::str>(value) || is_path_like(value)) {
    out.path = path_argument(value, "data");
    return out;
  }
  py::object items;
  if (py::hasattr(value, "iloc") && py::hasattr(value, "columns")) {  // a pandas DataFrame
    out.name = "<DataFrame>";
    py::list pairs;
    for (const py::handle c : value.attr("columns")) {
      pairs.append(py::make_tuple(c, value.attr("__getitem__")(c).attr("to_numpy")()));
    }
    items = pairs;
  } else if (py::hasattr(value, "items")) {
    out.name = "<arrays>";
    items = value.attr("items")();
  } else {
    throw py::type_error(
        fmt::format("data: expected a path, a mapping of column name -> array or "
                    "a pandas DataFrame, got {}",
                    py::type::of(value).attr("__name__").cast<std::string>()));
  }
  const py::object numpy = py::module_::import("numpy");
  bool first = true;
  for (const py::handle kv : items) {
    const auto pair = py::reinterpret_borrow<py::tuple>(kv);
    const std::string name = py::str(pair[0]).cast<std::string>();
    py::array a = numpy.attr("asarray")(pair[1]);
    if (a.ndim() != 1) {
      throw py::value_error(
          fmt::format("column '{}': expected a 1-D array, got {} dimensions", name, a.ndim()));
    }
    const auto rows = static_cast<std::size_t>(a.shape(0));
    if (!first && rows != out.rows) {
      throw py::value_error(
          fmt::format("column '{}' has {} rows, the columns before it {}", name, rows, out.rows));
    }
    out.rows = rows;
    first = false;
    io::BorrowedColumn c;
    c.name = name;
    const char kind = a.dtype().kind();
    if (kind == 'f' || kind == 'i' || kind == 'u' || kind == 'b') {
      // float64 and contiguous: as it is; anything else numeric: a float64 copy.
      auto doubles = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
      if (!doubles) throw py::error_already_set();
      c.values = doubles.data();
      out.arrays.push_back(std::move(doubles));
    }
    out.columns.push_back(std::move(c));
  }
  return out;
}

SourceArgument setup_argument(py::handle value) {
  if (!py::isinstance<py::dict>(value)) return source_argument(value, ".toml", "<setup>", "setup");
  SourceArgument out;
  std::ostringstream text;
  text << to_table(value, "setup") << '\n';
  out.text = text.str();
  out.name = "<setup dict>";
  return out;
}

}  // namespace mountscreen::python
