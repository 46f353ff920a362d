#include "conversions.h"

#include <climits>
#include <cmath>

#include <pybind11/eigen.h>

#include "skinning/error.h"
#include "skinning/rotation.h"

namespace skinning::python {
namespace {

std::string typeName(py::handle object) { return Py_TYPE(object.ptr())->tp_name; }

std::string shapeText(const py::array& a) {
  std::string text = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) text += (d ? ", " : "") + std::to_string(a.shape(d));
  return text + (a.ndim() == 1 ? ",)" : ")");
}

std::string indexText(Eigen::Index n) { return n < 0 ? "any" : std::to_string(n); }

// A numpy array of any dtype made from `object`; Error if numpy cannot make one
// of numbers from it.
py::array numericArray(py::handle object, const std::string& what, const std::string& expected) {
  if (object.is_none()) throw Error(what + ": expected an array (" + expected + "), got None");
  py::array a = py::array::ensure(object);
  if (!a) throw Error(what + ": expected an array of numbers (" + expected + "), got " + typeName(object));
  const char kind = a.dtype().kind();
  if (kind != 'b' && kind != 'i' && kind != 'u' && kind != 'f')
    throw Error(what + ": expected real numbers (" + expected + "), got an array of dtype " +
                py::str(a.dtype()).cast<std::string>());
  return a;
}

py::array_t<double> doubleArray(py::handle object, const std::string& what, const std::string& expected) {
  py::array a = numericArray(object, what, expected);
  auto d = py::array_t<double, py::array::forcecast>::ensure(a);
  if (!d) throw Error(what + ": cannot convert to float64 (" + expected + ")");
  return d;
}

bool isNumpyBool(py::handle value) { return typeName(value) == std::string("numpy.bool_"); }

std::string parameterText(py::handle key, py::handle value) {
  if (PyBool_Check(value.ptr()) || isNumpyBool(value)) return PyObject_IsTrue(value.ptr()) ? "true" : "false";
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (PyFloat_Check(value.ptr())) return py::repr(value).cast<std::string>();
  if (PyIndex_Check(value.ptr()))
    return py::str(py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()))).cast<std::string>();
  if (PyNumber_Check(value.ptr())) {  // numpy.float32 and other real numbers
    py::object f = py::reinterpret_steal<py::object>(PyNumber_Float(value.ptr()));
    if (!f) throw py::error_already_set();
    return py::repr(f).cast<std::string>();
  }
  if (py::hasattr(value, "__fspath__")) return py::module_::import("os").attr("fspath")(value).cast<std::string>();
  throw py::type_error("parameter '" + py::str(key).cast<std::string>() +
                       "': expected a str, int, float, bool or path, got " + typeName(value));
}

}  // namespace

std::vector<std::string> parameterAssignments(py::handle parameters) {
  std::vector<std::string> out;
  if (parameters.is_none()) return out;
  if (py::isinstance<py::dict>(parameters)) {
    for (auto item : py::reinterpret_borrow<py::dict>(parameters)) {
      if (!py::isinstance<py::str>(item.first))
        throw py::type_error("parameter names must be str, got " + typeName(item.first));
      out.push_back(item.first.cast<std::string>() + "=" + parameterText(item.first, item.second));
    }
    return out;
  }
  if (py::isinstance<py::str>(parameters)) return {parameters.cast<std::string>()};
  if (!py::isinstance<py::iterable>(parameters))
    throw py::type_error("parameters: expected a dict, a list of \"key=value\" strings or None, got " +
                         typeName(parameters));
  for (auto item : py::reinterpret_borrow<py::iterable>(parameters)) {
    if (!py::isinstance<py::str>(item))
      throw py::type_error("parameters: expected \"key=value\" strings, got " + typeName(item));
    out.push_back(item.cast<std::string>());
  }
  return out;
}

Eigen::MatrixXd matrixArgument(py::handle array, const std::string& what, const std::string& expected,
                               Eigen::Index rows, Eigen::Index cols) {
  // The shape is checked before the conversion to float64, which copies (a
  // broadcast view of 10^9 rows must be an error about its shape, not MemoryError).
  const py::array raw = numericArray(array, what, expected);
  if (raw.ndim() != 2) throw Error(what + ": expected a 2-D array (" + expected + "), got shape " + shapeText(raw));
  if ((rows >= 0 && raw.shape(0) != rows) || (cols >= 0 && raw.shape(1) != cols))
    throw Error(what + ": expected shape (" + indexText(rows) + ", " + indexText(cols) + ") (" + expected + "), got " +
                shapeText(raw));
  py::array_t<double> a = doubleArray(raw, what, expected);
  const auto view = a.unchecked<2>();
  Eigen::MatrixXd M(view.shape(0), view.shape(1));
  for (py::ssize_t j = 0; j < view.shape(1); ++j)
    for (py::ssize_t i = 0; i < view.shape(0); ++i) M(i, j) = view(i, j);
  return M;
}

Eigen::VectorXi handlesArgument(py::handle array, int boneCount) {
  const std::string expected = "#V integers, a bone index or -1";
  py::array a = numericArray(array, "handles", expected);
  if (!(a.ndim() == 1 || (a.ndim() == 2 && a.shape(1) == 1)))
    throw Error("handles: expected a 1-D array (" + expected + "), got shape " + shapeText(a));
  const py::ssize_t n = a.shape(0);
  const char kind = a.dtype().kind();
  if (kind == 'b') throw Error("handles: expected integers (" + expected + "), got booleans");
  Eigen::VectorXi H(n);
  const std::string range = "outside -1.." + std::to_string(boneCount - 1);
  if (kind == 'f') {
    auto d = py::array_t<double, py::array::forcecast>::ensure(a.attr("reshape")(n));
    if (!d) throw Error("handles: cannot read the array");
    const auto v = d.unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) {
      if (!std::isfinite(v(i)) || v(i) != std::floor(v(i)))
        throw Error("handles: entry " + std::to_string(i) + " is " + py::repr(py::float_(v(i))).cast<std::string>() +
                    ", not an integer");
      if (v(i) < -1 || v(i) > boneCount - 1)
        throw Error("handles: entry " + std::to_string(i) + " is " + py::repr(py::float_(v(i))).cast<std::string>() +
                    ", " + range);
      H(i) = static_cast<int>(v(i));
    }
    return H;
  }
  auto l = py::array_t<long long, py::array::forcecast>::ensure(a.attr("reshape")(n));
  if (!l) throw Error("handles: cannot read the array");
  const auto v = l.unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    if (v(i) < -1 || v(i) > boneCount - 1)
      throw Error("handles: entry " + std::to_string(i) + " is " + std::to_string(v(i)) + ", " + range);
    H(i) = static_cast<int>(v(i));
  }
  return H;
}

PoseParameters poseArgument(int K, py::handle rotations, py::handle translations, py::handle world,
                            py::handle stretch) {
  PoseParameters pose = PoseParameters::rest(K);
  const Eigen::MatrixXd R = matrixArgument(rotations, "rotations", "K x 4 quaternions (x, y, z, w)", K, 4);
  int nonUnit = 0;
  for (int b = 0; b < K; ++b) {
    bool wasUnit = true;
    pose.local[static_cast<std::size_t>(b)] =
        normalizedOrThrow(quaternionFromXYZW(R.row(b).transpose()), "rotations: bone " + std::to_string(b), &wasUnit);
    nonUnit += !wasUnit;
  }
  if (nonUnit)
    warn("rotations: " + std::to_string(nonUnit) + " of " + std::to_string(K) +
         " quaternions were not of unit length; normalized");
  if (!translations.is_none()) {
    const Eigen::MatrixXd T = matrixArgument(translations, "translations", "K x 3 head displacements", K, 3);
    if (!T.allFinite()) throw Error("translations contain NaN or infinite values");
    pose.translation.resize(static_cast<std::size_t>(K));
    for (int b = 0; b < K; ++b) pose.translation[static_cast<std::size_t>(b)] = T.row(b).transpose();
  }
  if (!world.is_none()) {
    py::array_t<double> w = doubleArray(world, "world_translation", "3 numbers");
    if (w.size() != 3) throw Error("world_translation: expected 3 numbers, got shape " + shapeText(w));
    auto flat = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(w);
    const double* p = flat.data();
    pose.worldTranslation = Eigen::Vector3d(p[0], p[1], p[2]);
    if (!pose.worldTranslation.allFinite()) throw Error("world_translation contains NaN or infinite values");
  }
  if (!stretch.is_none()) {
    py::array_t<double> s = doubleArray(stretch, "stretch", "K x 3 x 3 symmetric matrices");
    if (s.ndim() != 3 || s.shape(0) != K || s.shape(1) != 3 || s.shape(2) != 3)
      throw Error("stretch: expected shape (" + std::to_string(K) + ", 3, 3), got " + shapeText(s));
    const auto v = s.unchecked<3>();
    pose.stretch.resize(static_cast<std::size_t>(K));
    for (int b = 0; b < K; ++b) {
      Eigen::Matrix3d S;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) S(i, j) = v(b, i, j);
      if (!S.allFinite()) throw Error("stretch: bone " + std::to_string(b) + " has NaN or infinite values");
      pose.stretch[static_cast<std::size_t>(b)] = S;
    }
  }
  return pose;
}

py::dict poseToDict(const PoseParameters& pose) {
  const auto K = static_cast<Eigen::Index>(pose.local.size());
  Eigen::MatrixXd R(K, 4);
  for (Eigen::Index b = 0; b < K; ++b) R.row(b) = quaternionToXYZW(pose.local[static_cast<std::size_t>(b)]).transpose();
  py::dict d;
  d["rotations"] = py::cast(std::move(R));
  if (pose.translation.empty()) {
    d["translations"] = py::none();
  } else {
    Eigen::MatrixXd T(K, 3);
    for (Eigen::Index b = 0; b < K; ++b) T.row(b) = pose.translation[static_cast<std::size_t>(b)].transpose();
    d["translations"] = py::cast(std::move(T));
  }
  if (pose.stretch.empty()) {
    d["stretch"] = py::none();
  } else {
    py::array_t<double> S({static_cast<py::ssize_t>(K), py::ssize_t(3), py::ssize_t(3)});
    auto v = S.mutable_unchecked<3>();
    for (Eigen::Index b = 0; b < K; ++b)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) v(b, i, j) = pose.stretch[static_cast<std::size_t>(b)](i, j);
    d["stretch"] = S;
  }
  d["world_translation"] = py::cast(Eigen::VectorXd(pose.worldTranslation));
  return d;
}

double secondsArgument(py::handle value, const char* what) {
  if (value.is_none() || !PyNumber_Check(value.ptr()))
    throw py::type_error(std::string(what) + ": expected a number of seconds, got " + typeName(value));
  py::object f = py::reinterpret_steal<py::object>(PyNumber_Float(value.ptr()));
  if (!f) throw py::error_already_set();
  const double seconds = f.cast<double>();
  if (!std::isfinite(seconds)) throw Error(std::string(what) + " must be finite");
  return seconds;
}

py::dict statisticsDict(const Statistics& statistics) {
  py::dict d;
  for (const auto& [name, value] : statistics) d[py::str(name)] = value;
  return d;
}

py::object parameterValue(const ParameterValue& value) {
  if (const auto* d = std::get_if<double>(&value)) return py::float_(*d);
  if (const auto* i = std::get_if<long long>(&value)) return py::int_(*i);
  if (const auto* b = std::get_if<bool>(&value)) return py::bool_(*b);
  return py::str(std::get<std::string>(value));
}

}  // namespace skinning::python
