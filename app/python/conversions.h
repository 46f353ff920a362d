#pragma once
// Conversions between Python objects (numpy arrays, dicts) and the core's types.
// All of them need the GIL. Bad input is a skinning::Error (raised in Python as
// skinning.Error) naming the argument, the expected shape and the one given; a
// container of the wrong type (a parameter value that is a list, say) is a
// TypeError.
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <Eigen/Core>

#include "skinning/animation.h"
#include "skinning/plugin/interfaces.h"
#include "skinning/plugin/parameters.h"

namespace skinning::python {

namespace py = pybind11;

// Method parameters as the core's "key=value" strings, from None (none), a dict
// {name: str | int | float | bool | os.PathLike} or a str / sequence of str
// "key=value". Floats are written with repr() (shortest text that reads back
// exactly), bools as true/false.
std::vector<std::string> parameterAssignments(py::handle parameters);

// A 2-D array of numbers (any dtype numpy casts to float64, C- or F-ordered,
// any strides, nested lists) copied into a column-major matrix. rows/cols < 0:
// any. `expected` describes the shape for the message, e.g. "#V x K".
Eigen::MatrixXd matrixArgument(py::handle array, const std::string& what, const std::string& expected,
                               Eigen::Index rows = -1, Eigen::Index cols = -1);

// #V integers (1-D, or #V x 1): bone index or -1. Integer dtypes of any width;
// floats only when every value is a whole number. The range -1..K-1 and the
// length are checked by the Session.
Eigen::VectorXi handlesArgument(py::handle array, int boneCount);

// A pose of K bones: rotations K x 4 (x, y, z, w), normalised (non-unit ones
// with a warning, zero or non-finite ones an error); translations K x 3 or None;
// world translation 3 numbers or None; stretch K x 3 x 3 or None.
PoseParameters poseArgument(int boneCount, py::handle rotations, py::handle translations, py::handle world,
                            py::handle stretch);
// The inverse: {"rotations", "translations" (None when empty), "stretch" (None
// when empty), "world_translation"}.
py::dict poseToDict(const PoseParameters& pose);

// Finite seconds (float(t), with a message naming `what` otherwise).
double secondsArgument(py::handle value, const char* what);

py::dict statisticsDict(const Statistics& statistics);
py::object parameterValue(const ParameterValue& value);

// A read-only numpy view of M (column-major: F-ordered), owned by `owner`,
// which keeps M alive. 1-D for column vectors.
template <class Derived>
py::array readOnlyView(const Eigen::PlainObjectBase<Derived>& M, py::handle owner) {
  using Scalar = typename Derived::Scalar;
  static_assert(!Derived::IsRowMajor || Derived::ColsAtCompileTime == 1, "column-major matrices only");
  const auto size = static_cast<py::ssize_t>(sizeof(Scalar));
  std::vector<py::ssize_t> shape, strides;
  if constexpr (Derived::ColsAtCompileTime == 1) {
    shape = {static_cast<py::ssize_t>(M.rows())};
    strides = {size};
  } else {
    shape = {static_cast<py::ssize_t>(M.rows()), static_cast<py::ssize_t>(M.cols())};
    strides = {size, size * static_cast<py::ssize_t>(M.rows())};
  }
  py::array view(py::dtype::of<Scalar>(), shape, strides, M.data(), owner);
  view.attr("setflags")(py::arg("write") = false);
  return view;
}

}  // namespace skinning::python
