#include "python/errors.hpp"

#include <exception>

namespace mountscreen::python {

namespace py = pybind11;

namespace {

constexpr const char* kInputErrorDoc =
    "Unusable input (a setup, rule or data file, an argument): what `screen` reports with "
    "exit code 2.\n\n`diagnostics` is a list of dicts {code, severity, file, line, column, "
    "length, byte_offset, message, hint}; str() is the text the `screen` program prints.";
constexpr const char* kRunErrorDoc =
    "A run that failed for a reason outside its input (an output that cannot be written): "
    "what `screen` reports with exit code 1. Same attributes as InputError.";

// Sets the Python error (a translator returns with it set).
void raise(const char* type_name, const Diagnostics& ds, std::string_view source) {
  const py::object type = py::module_::import("mountscreen._mountscreen").attr(type_name);
  py::object error = type(py::str(render_text(ds, source)));
  error.attr("diagnostics") = diagnostics_to_python(ds);
  PyErr_SetObject(type.ptr(), error.ptr());
}

}  // namespace

py::list diagnostics_to_python(const Diagnostics& ds) {
  py::list out;
  for (const Diagnostic& d : ds) {
    py::dict item;
    item["code"] = d.code;
    item["severity"] = std::string(to_string(d.severity));
    item["file"] = d.span.file;
    item["line"] = d.span.line;
    item["column"] = d.span.column;
    item["length"] = d.span.length;
    item["byte_offset"] =
        d.span.byte_offset ? py::object(py::int_(*d.span.byte_offset)) : py::none();
    item["message"] = d.message;
    item["hint"] = d.hint;
    out.append(std::move(item));
  }
  return out;
}

void warn(const Diagnostics& warnings, std::string_view source_text) {
  if (warnings.empty()) return;
  const std::string text = render_text(warnings, source_text);
  if (PyErr_WarnEx(PyExc_UserWarning, text.c_str(), 1) != 0) throw py::error_already_set();
}

void register_errors(py::module_& m) {
  m.attr("InputError") = py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(
      "mountscreen.InputError", kInputErrorDoc, PyExc_ValueError, nullptr));
  m.attr("RunError") = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("mountscreen.RunError", kRunErrorDoc, PyExc_RuntimeError, nullptr));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      raise("InputError", e.diagnostics(), e.source_text());
    } catch (const RunError& e) {
      raise("RunError", e.diagnostics(), {});
    }
  });
}

}  // namespace mountscreen::python
