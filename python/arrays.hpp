// Tables as dicts of NumPy arrays, both ways. Called with the GIL held.
//
//   column value type     NumPy array (no NULL)   with NULLs
//   float64, float32      float64, float32         NaN in the NULL rows (as stored)
//   int64, int32          int64, int32             float64, NaN in the NULL rows
//   boolean               bool                     float64 (1.0, 0.0), NaN in the NULL rows
//   string                object (str)             None in the NULL rows
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "engine/io/table.hpp"

namespace mountscreen::python {

// The columns of `table` in order, name -> 1-D array. Numeric columns without NULLs
// hand their storage to the array (no copy); the array owns it from then on.
pybind11::dict table_to_python(io::Table&& table);

// A mapping of column name -> 1-D array-like (NumPy arrays, lists) as a table (a copy):
// float64/float32 arrays stay so, integer arrays become int32 (up to 32 bits, signed)
// or int64, bool arrays boolean, str/object arrays string (None: NULL). ValueError for
// columns of different lengths or not 1-D, TypeError for another dtype.
io::Table table_from_python(pybind11::handle columns);

}  // namespace mountscreen::python
