#include "python/arrays.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <memory>
#include <type_traits>

namespace mountscreen::python {

namespace py = pybind11;

namespace {

// An array over the storage of `values`, which it takes over (freed with the array).
template <class T>
py::array adopt(std::vector<T>&& values, const py::dtype& dtype) {
  auto owned = std::make_unique<std::vector<T>>(std::move(values));
  const std::vector<T>* raw = owned.get();
  py::capsule free(owned.release(), [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array(dtype, {static_cast<py::ssize_t>(raw->size())},
                   {static_cast<py::ssize_t>(sizeof(T))}, raw->data(), free);
}

// A float64 copy with NaN in the NULL rows.
template <class T>
py::array with_nan(const std::vector<T>& values, const std::vector<std::uint8_t>& validity) {
  std::vector<double> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    out[i] =
        validity[i] ? static_cast<double>(values[i]) : std::numeric_limits<double>::quiet_NaN();
  }
  return adopt(std::move(out), py::dtype::of<double>());
}

py::array strings(const io::Column& column) {
  const io::StringVector& s = column.strings();
  py::array out(py::dtype("O"), std::vector<py::ssize_t>{static_cast<py::ssize_t>(s.size())},
                std::vector<py::ssize_t>{}, nullptr);
  auto** items = static_cast<PyObject**>(out.mutable_data());
  for (std::size_t i = 0; i < s.size(); ++i) {
    PyObject* item = nullptr;
    if (column.is_valid(i)) {
      const std::string_view v = s[i];
      item = PyUnicode_DecodeUTF8(v.data(), static_cast<py::ssize_t>(v.size()), "replace");
      if (item == nullptr) throw py::error_already_set();
    } else {
      item = Py_None;
      Py_INCREF(item);
    }
    Py_XDECREF(items[i]);
    items[i] = item;
  }
  return out;
}

template <class T>
py::array numeric(io::Column& column) {
  auto& values = column.as<T>();
  if constexpr (std::is_floating_point_v<T>) {
    return adopt(std::move(values), py::dtype::of<T>());  // NULL rows hold NaN already
  } else {
    if (!column.validity.empty() && column.null_count() > 0)
      return with_nan(values, column.validity);
    return adopt(std::move(values), py::dtype::of<T>());
  }
}

py::array to_array(io::Column& column) {
  switch (column.descriptor.value_type) {
    case io::ValueType::float64:
      return numeric<double>(column);
    case io::ValueType::float32:
      return numeric<float>(column);
    case io::ValueType::int64:
      return numeric<std::int64_t>(column);
    case io::ValueType::int32:
      return numeric<std::int32_t>(column);
    case io::ValueType::boolean: {
      auto& values = column.as<std::uint8_t>();
      if (!column.validity.empty() && column.null_count() > 0)
        return with_nan(values, column.validity);
      return adopt(std::move(values), py::dtype("bool"));
    }
    case io::ValueType::string:
      return strings(column);
    case io::ValueType::unsupported:
      break;
  }
  throw std::logic_error("table_to_python: a column of an unsupported type was read");
}

std::string type_name(py::handle value) {
  return py::type::of(value).attr("__name__").cast<std::string>();
}

template <class T>
io::Column copy_numeric(const std::string& name, const py::array& a, io::ValueType type) {
  const auto typed = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!typed) throw py::error_already_set();
  io::Column c;
  c.descriptor = io::make_descriptor(name, type, false);
  const T* data = typed.data();
  c.values = std::vector<T>(data, data + typed.size());
  return c;
}

io::Column copy_strings(const std::string& name, const py::array& a) {
  io::Column c;
  c.descriptor = io::make_descriptor(name, io::ValueType::string, false);
  io::StringVector s;
  std::vector<std::uint8_t> validity;
  bool has_null = false;
  for (const py::handle item : a.attr("tolist")()) {
    const bool null =
        item.is_none() || (py::isinstance<py::float_>(item) && std::isnan(item.cast<double>()));
    if (!null && !py::isinstance<py::str>(item) && !py::isinstance<py::bytes>(item)) {
      throw py::type_error(fmt::format("column '{}': a {} is no string (str, or None for NULL)",
                                       name, type_name(item)));
    }
    s.push_back(null ? std::string() : item.cast<std::string>());
    validity.push_back(null ? 0 : 1);
    has_null = has_null || null;
  }
  c.values = std::move(s);
  if (has_null) {
    c.descriptor.nullable = true;
    c.validity = std::move(validity);
  }
  return c;
}

io::Column column_from_python(const std::string& name, py::handle value) {
  const py::array a = py::module_::import("numpy").attr("asarray")(value);
  if (a.ndim() != 1) {
    throw py::value_error(
        fmt::format("column '{}': expected a 1-D array, got {} dimensions", name, a.ndim()));
  }
  const char kind = a.dtype().kind();
  const auto size = a.dtype().itemsize();
  switch (kind) {
    case 'f':
      return size == 4 ? copy_numeric<float>(name, a, io::ValueType::float32)
                       : copy_numeric<double>(name, a, io::ValueType::float64);
    case 'i':
    case 'u':
      return kind == 'i' && size <= 4 ? copy_numeric<std::int32_t>(name, a, io::ValueType::int32)
                                      : copy_numeric<std::int64_t>(name, a, io::ValueType::int64);
    case 'b':
      return copy_numeric<std::uint8_t>(name, a.attr("view")("uint8"), io::ValueType::boolean);
    case 'U':
    case 'S':
    case 'O':
      return copy_strings(name, a);
    default:
      throw py::type_error(
          fmt::format("column '{}': arrays of dtype {} cannot be stored (numbers, "
                      "bools and strings can)",
                      name, py::str(a.dtype()).cast<std::string>()));
  }
}

}  // namespace

py::dict table_to_python(io::Table&& table) {
  py::dict out;
  for (io::Column& c : table.columns) out[py::str(c.descriptor.name)] = to_array(c);
  return out;
}

io::Table table_from_python(py::handle columns) {
  if (!py::hasattr(columns, "items")) {
    throw py::type_error(fmt::format("columns: expected a mapping of column name -> array, got {}",
                                     type_name(columns)));
  }
  io::Table t;
  bool first = true;
  for (const py::handle kv : columns.attr("items")()) {
    const auto pair = py::reinterpret_borrow<py::tuple>(kv);
    const std::string name = py::str(pair[0]).cast<std::string>();
    io::Column c = column_from_python(name, pair[1]);
    if (!first && c.size() != t.num_rows) {
      throw py::value_error(fmt::format("column '{}' has {} rows, the columns before it {}", name,
                                        c.size(), t.num_rows));
    }
    t.num_rows = c.size();
    first = false;
    t.columns.push_back(std::move(c));
  }
  return t;
}

}  // namespace mountscreen::python
