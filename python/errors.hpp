// The engine's errors as Python exceptions: InputError (bad input; the CLI's exit 2)
// and RunError (a run that failed outside its input; exit 1). Each carries
// `diagnostics`, a list of dicts {code, severity, file, line, column, length,
// byte_offset, message, hint}, and its str() is the text the `screen` program prints
// for it (engine/diag/diagnostic.hpp render_text).
#pragma once

#include <pybind11/pybind11.h>

#include "engine/diag/diagnostic.hpp"

namespace mountscreen::python {

// Defines mountscreen._mountscreen.InputError (a ValueError) and RunError (a
// RuntimeError) in `m` and translates the C++ exceptions into them.
void register_errors(pybind11::module_& m);

// `ds` as the list of dicts of InputError.diagnostics (also used for warnings).
pybind11::list diagnostics_to_python(const Diagnostics& ds);

// Issues every diagnostic of `warnings` (severity warning) as one Python
// UserWarning whose text is the rendered diagnostics, as the CLI prints them.
void warn(const Diagnostics& warnings, std::string_view source_text = {});

}  // namespace mountscreen::python
