#include "skinning/rotation.h"

#include <Eigen/SVD>

#include <array>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "skinning/error.h"

namespace skinning {
namespace {

int axisIndex(char c) {
  switch (c) {
    case 'X':
    case 'x':
      return 0;
    case 'Y':
    case 'y':
      return 1;
    case 'Z':
    case 'z':
      return 2;
    default:
      throw Error(std::string("Euler axes: unknown axis '") + c + "'");
  }
}

std::array<int, 3> parseAxes(const std::string& axes) {
  if (axes.size() != 3) throw Error("Euler axes must name three axes, e.g. \"XYZ\"");
  std::array<int, 3> a{axisIndex(axes[0]), axisIndex(axes[1]), axisIndex(axes[2])};
  if (a[0] == a[1] || a[1] == a[2]) throw Error("Euler axes: consecutive axes must differ");
  return a;
}

Eigen::Quaterniond quaternionProduct(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a * b; }

Eigen::Quaterniond add(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::Quaterniond(a.coeffs() + b.coeffs());
}
Eigen::Quaterniond scale(const Eigen::Quaterniond& a, double s) { return Eigen::Quaterniond(a.coeffs() * s); }

}  // namespace

Eigen::Matrix3d eulerToMatrix(const Eigen::Vector3d& angles, const std::string& axes) {
  const auto a = parseAxes(axes);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) R = R * Eigen::AngleAxisd(angles[i], Eigen::Vector3d::Unit(a[i])).toRotationMatrix();
  return R;
}

Eigen::Vector3d matrixToEuler(const Eigen::Matrix3d& R, const std::string& axes) {
  const auto a = parseAxes(axes);
  return R.eulerAngles(a[0], a[1], a[2]);
}

Eigen::Quaterniond matrixToQuaternion(const Eigen::Matrix3d& R) { return Eigen::Quaterniond(R).normalized(); }
Eigen::Matrix3d quaternionToMatrix(const Eigen::Quaterniond& q) { return q.normalized().toRotationMatrix(); }

Eigen::Quaterniond axisAngleToQuaternion(const Eigen::Vector3d& axis, double angle) {
  if (axis.norm() == 0.0) throw Error("axis-angle: zero axis");
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
}

Eigen::Vector3d quaternionToRotationVector(const Eigen::Quaterniond& q) { return 2.0 * quaternionLog(q); }

Eigen::Quaterniond quaternionFromXYZW(const Eigen::Vector4d& v) { return Eigen::Quaterniond(v[3], v[0], v[1], v[2]); }
Eigen::Vector4d quaternionToXYZW(const Eigen::Quaterniond& q) { return q.coeffs(); }

Eigen::Quaterniond normalizedOrThrow(const Eigen::Quaterniond& q, const std::string& where, bool* wasUnit) {
  const double n = q.norm();
  if (!std::isfinite(n)) throw Error(where + ": quaternion has a NaN or infinite component");
  if (n < 1e-12) throw Error(where + ": zero quaternion is not a rotation");
  if (wasUnit) *wasUnit = std::abs(n - 1.0) <= 1e-5;  // file round-off (7-8 digits) is not worth a warning
  return scale(q, 1.0 / n);
}

Eigen::Quaterniond slerpShortest(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t) {
  // Eigen's slerp already follows the shorter arc; make the choice explicit so the
  // behaviour does not depend on that implementation detail.
  const Eigen::Quaterniond target = a.dot(b) < 0 ? scale(b, -1.0) : b;
  return a.slerp(t, target).normalized();
}

Eigen::Vector3d quaternionLog(const Eigen::Quaterniond& qIn) {
  Eigen::Quaterniond q = qIn.w() < 0 ? scale(qIn, -1.0) : qIn;
  const double s = q.vec().norm();
  if (s < 1e-12) return q.vec();  // log q ~ v for small angles
  const double halfAngle = std::atan2(s, q.w());
  return q.vec() * (halfAngle / s);
}

Eigen::Quaterniond quaternionExp(const Eigen::Vector3d& v) {
  const double halfAngle = v.norm();
  if (halfAngle < 1e-12) return Eigen::Quaterniond(1.0, v.x(), v.y(), v.z()).normalized();
  const Eigen::Vector3d axis = v / halfAngle;
  const double s = std::sin(halfAngle);
  return Eigen::Quaterniond(std::cos(halfAngle), s * axis.x(), s * axis.y(), s * axis.z());
}

Eigen::Quaterniond markleyAverage(const Eigen::Matrix4d& M) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(M);
  const Eigen::Vector4d v = solver.eigenvectors().col(3);  // eigenvalues ascend
  Eigen::Quaterniond q(v[3], v[0], v[1], v[2]);
  if (q.w() < 0) q = scale(q, -1.0);
  return q.normalized();
}

Eigen::Quaterniond markleyAverage(const std::vector<Eigen::Quaterniond>& quaternions,
                                  const std::vector<double>& weights) {
  if (quaternions.size() != weights.size() || quaternions.empty())
    throw Error("markleyAverage: need as many weights as quaternions, and at least one");
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (std::size_t i = 0; i < quaternions.size(); ++i) {
    const Eigen::Vector4d c = quaternions[i].normalized().coeffs();
    M.noalias() += weights[i] * c * c.transpose();
  }
  return markleyAverage(M);
}

RigidTransform RigidTransform::operator*(const RigidTransform& o) const {
  return {(rotation * o.rotation).normalized(), rotation * o.translation + translation};
}

RigidTransform RigidTransform::inverse() const {
  const Eigen::Quaterniond inv = rotation.conjugate();
  return {inv, -(inv * translation)};
}

Eigen::Matrix4d RigidTransform::matrix() const {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = rotation.toRotationMatrix();
  M.topRightCorner<3, 1>() = translation;
  return M;
}

DualQuaternion DualQuaternion::fromRigid(const RigidTransform& T) {
  DualQuaternion d;
  d.real = T.rotation.normalized();
  const Eigen::Quaterniond t(0.0, T.translation.x(), T.translation.y(), T.translation.z());
  d.dual = scale(quaternionProduct(t, d.real), 0.5);
  return d;
}

RigidTransform DualQuaternion::toRigid() const {
  // t = 2 * dual * conj(real)
  const Eigen::Quaterniond t = scale(quaternionProduct(dual, real.conjugate()), 2.0);
  return {real, t.vec()};
}

DualQuaternion DualQuaternion::normalized() const {
  const double n = real.norm();
  DualQuaternion d;
  d.real = scale(real, 1.0 / n);
  Eigen::Quaterniond dd = scale(dual, 1.0 / n);
  // Enforce real . dual = 0 (the second unit condition).
  d.dual = add(dd, scale(d.real, -d.real.dot(dd)));
  return d;
}

Eigen::Vector3d DualQuaternion::transformPoint(const Eigen::Vector3d& x) const { return toRigid().apply(x); }

Eigen::Matrix3d closestRotation(const Eigen::Matrix3d& A) {
  // A = U S V^T; the rotation is U V^T, with the sign fixed so it is proper.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d& V = svd.matrixV();
  if ((U * V.transpose()).determinant() < 0) U.col(2) *= -1;
  return U * V.transpose();
}

Eigen::Quaterniond rotationOfPolarDecomposition(const Eigen::Matrix3d& A) {
  return Eigen::Quaterniond(closestRotation(A)).normalized();
}

}  // namespace skinning
