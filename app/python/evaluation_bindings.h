#pragma once
// The evaluation harness in the Python module (see evaluation_bindings.cpp).
#include <pybind11/pybind11.h>

namespace skinning::python {
void bindEvaluation(pybind11::module_& m);
}  // namespace skinning::python
