// The screening entry points of the Python module: screen, compare, tune, rank.
#pragma once

#include <pybind11/pybind11.h>

namespace mountscreen::python {

void register_screening(pybind11::module_& m);

}  // namespace mountscreen::python
