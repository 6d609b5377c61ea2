// Block specs as Python dicts (sensorflow.describe), and Python dicts as block specs (blocks
// written in Python): one mapping in each direction, so that what describe() shows is what a
// Python block declares.
#pragma once

#include "runtime/plugin_registry.hpp"

#include <pybind11/pybind11.h>

namespace sensorflow::python {

/// type, doc, kind, inputs, outputs, parameters (with defaults, units, limits, choices),
/// missing (policy and what the block does), production, alignment, plugin (its file).
pybind11::dict spec_to_dict(const runtime::RegisteredBlock& block);

/// A Python value (number, bool, str, list, dict) as a parameter value; TypeError otherwise.
Value value_from_python(const pybind11::handle& object);
pybind11::object value_to_python(const Value& value);

/// The spec a Python block class declares in its `spec` dict: type, doc, inputs, outputs
/// (names, or dicts with name/doc/unit/optional), params ({name: {type, default, doc, unit,
/// min, max, choices, required}}) and missing ((policy, what it does)). ValueError when a field
/// is wrong.
BlockSpec spec_from_dict(const pybind11::dict& spec);

} // namespace sensorflow::python
