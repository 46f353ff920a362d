#pragma once
// Rotation toolkit: conversions between Euler angles, matrices, axis-angle and
// quaternions (Eigen's), shortest-arc SLERP, quaternion log/exp, the Markley
// weighted average and unit dual quaternions for rigid transforms.
//
// Quaternions in files are [x y z w]; Eigen's constructor takes (w, x, y, z).
// References: Grassia 1998 (exponential map), Kavan et al. 2007 and Kenwright
// 2012 (dual quaternions), Markley et al. 2007 (averaging quaternions).
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace skinning {

// ---- conversions -----------------------------------------------------------
// Euler angles (radians) about the axes named in `axes` (e.g. "XYZ", "ZYX"),
// composed as R = R_axes[0](angles[0]) * R_axes[1](angles[1]) * R_axes[2](angles[2]).
Eigen::Matrix3d eulerToMatrix(const Eigen::Vector3d& angles, const std::string& axes = "XYZ");
// Inverse of eulerToMatrix for the same axes; angles[0] in [0, pi] as in Eigen.
Eigen::Vector3d matrixToEuler(const Eigen::Matrix3d& R, const std::string& axes = "XYZ");
Eigen::Quaterniond matrixToQuaternion(const Eigen::Matrix3d& R);
Eigen::Matrix3d quaternionToMatrix(const Eigen::Quaterniond& q);
Eigen::Quaterniond axisAngleToQuaternion(const Eigen::Vector3d& axis, double angle);
// Rotation vector (axis * angle, angle in [0, pi]) of a unit quaternion.
Eigen::Vector3d quaternionToRotationVector(const Eigen::Quaterniond& q);

// [x y z w] (file order) <-> quaternion.
Eigen::Quaterniond quaternionFromXYZW(const Eigen::Vector4d& xyzw);
Eigen::Vector4d quaternionToXYZW(const Eigen::Quaterniond& q);

// Returns q / |q|. Throws Error (message prefixed by `where`) for a zero or
// non-finite quaternion; `wasUnit` reports whether |q| was 1 within 1e-5.
Eigen::Quaterniond normalizedOrThrow(const Eigen::Quaterniond& q, const std::string& where, bool* wasUnit = nullptr);

// ---- interpolation and averaging --------------------------------------------
// SLERP along the shortest arc: q(0) = a, q(1) = b (up to sign), for unit a, b.
Eigen::Quaterniond slerpShortest(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t);

// Logarithm (a pure quaternion, returned as the 3-vector v with log q = (0, v))
// and exponential of unit quaternions. log picks the representative with w >= 0.
Eigen::Vector3d quaternionLog(const Eigen::Quaterniond& q);
Eigen::Quaterniond quaternionExp(const Eigen::Vector3d& v);

// Markley average: the unit q maximizing q^T (sum_i w_i q_i q_i^T) q, i.e. the
// eigenvector of the largest eigenvalue of the 4x4 weighted outer-product sum.
// Sign-independent (q_i and -q_i count the same). quaternions and weights have
// the same length; weights >= 0 with a positive sum.
Eigen::Quaterniond markleyAverage(const std::vector<Eigen::Quaterniond>& quaternions,
                                  const std::vector<double>& weights);
// The same from an accumulated 4x4 matrix M = sum_i w_i q_i q_i^T in (x, y, z, w) coefficient order.
Eigen::Quaterniond markleyAverage(const Eigen::Matrix4d& M);

// ---- rigid transforms -------------------------------------------------------
// x -> rotation * x + translation.
// The rotation closest to a 3 x 3 matrix A (Frobenius norm): U V^T from the SVD
// A = U S V^T, with the smallest singular direction flipped when U V^T would be
// a reflection. For det(A) > 0 it is the R of the polar decomposition A = R S.
Eigen::Matrix3d closestRotation(const Eigen::Matrix3d& A);
// The same as a unit quaternion.
Eigen::Quaterniond rotationOfPolarDecomposition(const Eigen::Matrix3d& A);

struct RigidTransform {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  RigidTransform operator*(const RigidTransform& other) const;  // this after other
  RigidTransform inverse() const;
  Eigen::Matrix4d matrix() const;
};

// Unit dual quaternion q = real + eps * dual with dual = 0.5 * (0, t) * real.
struct DualQuaternion {
  Eigen::Quaterniond real = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond dual = Eigen::Quaterniond(0, 0, 0, 0);

  static DualQuaternion fromRigid(const RigidTransform& T);
  // For a unit dual quaternion (see normalized()).
  RigidTransform toRigid() const;
  // Divides by |real| and removes the component of dual along real, giving a
  // unit dual quaternion. Requires |real| > 0.
  DualQuaternion normalized() const;
  Eigen::Vector3d transformPoint(const Eigen::Vector3d& x) const;
};

}  // namespace skinning
