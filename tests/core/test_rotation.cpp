// Rotation toolkit: conversions, SLERP, log/exp, Markley average, rigid
// transforms and dual quaternions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core_test_util.h"
#include "skinning/rotation.h"

using namespace skinning;
using skinning::test::throwsError;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Angle of the rotation taking a to b (0 when equal up to sign).
double angleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return 2.0 * std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized()))));
}

class RandomRotations : public ::testing::Test {
 protected:
  std::mt19937 rng{20250516};
  Eigen::Quaterniond randomRotation() {
    std::normal_distribution<double> n;
    Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
    return q.normalized();
  }
  Eigen::Vector3d randomVector(double scale = 1.0) {
    std::uniform_real_distribution<double> u(-scale, scale);
    return {u(rng), u(rng), u(rng)};
  }
};

}  // namespace

TEST(Rotation, KnownValues) {
  // 90 degrees about z maps x to y.
  const Eigen::Quaterniond qz = axisAngleToQuaternion(Eigen::Vector3d::UnitZ(), kPi / 2);
  EXPECT_NEAR(qz.w(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(qz.z(), std::sqrt(0.5), 1e-15);
  EXPECT_TRUE((quaternionToMatrix(qz) * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-15));
  // Axis need not be unit.
  EXPECT_LT(angleBetween(axisAngleToQuaternion(Eigen::Vector3d(0, 0, 5), kPi / 2), qz), 1e-12);

  Eigen::Matrix3d Rx;
  Rx << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // +90 degrees about x
  EXPECT_TRUE(eulerToMatrix(Eigen::Vector3d(kPi / 2, 0, 0), "XYZ").isApprox(Rx, 1e-15));
  EXPECT_TRUE(matrixToEuler(Rx, "XYZ").isApprox(Eigen::Vector3d(kPi / 2, 0, 0), 1e-12));
  // Composition order: R = Rz(a) * Ry(b) for "ZYX" with c = 0.
  const Eigen::Matrix3d Rzy = eulerToMatrix(Eigen::Vector3d(0.3, -0.7, 0), "ZYX");
  const Eigen::Matrix3d expected =
      (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  EXPECT_TRUE(Rzy.isApprox(expected, 1e-15));

  // Rotation vector of 120 degrees about (1,1,1)/sqrt(3): the cyclic permutation x->y->z.
  const Eigen::Vector3d axis = Eigen::Vector3d::Ones().normalized();
  const Eigen::Quaterniond q120 = axisAngleToQuaternion(axis, 2 * kPi / 3);
  EXPECT_TRUE(quaternionToRotationVector(q120).isApprox(axis * 2 * kPi / 3, 1e-14));
  EXPECT_TRUE((q120 * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-14));

  // File order [x y z w].
  const Eigen::Quaterniond f = quaternionFromXYZW(Eigen::Vector4d(0.1, 0.2, 0.3, 0.9));
  EXPECT_EQ(f.x(), 0.1);
  EXPECT_EQ(f.y(), 0.2);
  EXPECT_EQ(f.z(), 0.3);
  EXPECT_EQ(f.w(), 0.9);
  EXPECT_EQ(quaternionToXYZW(f), Eigen::Vector4d(0.1, 0.2, 0.3, 0.9));
}

TEST(Rotation, InvalidInputsAreErrors) {
  EXPECT_TRUE(throwsError([] { axisAngleToQuaternion(Eigen::Vector3d::Zero(), 1.0); }, "zero axis"));
  EXPECT_TRUE(throwsError([] { eulerToMatrix(Eigen::Vector3d::Zero(), "XY"); }, "three axes"));
  EXPECT_TRUE(throwsError([] { eulerToMatrix(Eigen::Vector3d::Zero(), "XXY"); }, "consecutive axes must differ"));
  EXPECT_TRUE(throwsError([] { eulerToMatrix(Eigen::Vector3d::Zero(), "XYW"); }, "unknown axis 'W'"));
  EXPECT_TRUE(
      throwsError([] { normalizedOrThrow(Eigen::Quaterniond(0, 0, 0, 0), "row 3"); }, "row 3: zero quaternion"));
  EXPECT_TRUE(
      throwsError([] { normalizedOrThrow(Eigen::Quaterniond(NAN, 0, 0, 1), "row 4"); }, "row 4: quaternion has a NaN"));
  EXPECT_TRUE(throwsError([] { markleyAverage({}, {}); }, "at least one"));
  EXPECT_TRUE(throwsError([] { markleyAverage({Eigen::Quaterniond::Identity()}, {1.0, 2.0}); }, "as many weights"));
}

TEST(Rotation, NormalizedOrThrowReportsWhetherTheInputWasUnit) {
  bool unit = false;
  const Eigen::Quaterniond q = normalizedOrThrow(Eigen::Quaterniond(0, 0, 0, 0.85), "x", &unit);
  EXPECT_FALSE(unit);
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  EXPECT_EQ(q.z(), 1.0);
  normalizedOrThrow(Eigen::Quaterniond(1 + 5e-7, 0, 0, 0), "x", &unit);
  EXPECT_TRUE(unit);
}

TEST_F(RandomRotations, EulerMatrixQuaternionAxisAngleRoundTrips) {
  for (const char* axes : {"XYZ", "ZYX", "YXZ", "ZXZ", "XYX"}) {
    for (int i = 0; i < 50; ++i) {
      SCOPED_TRACE(std::string(axes) + " #" + std::to_string(i));
      const Eigen::Quaterniond q = randomRotation();
      const Eigen::Matrix3d R = quaternionToMatrix(q);
      // matrix -> Euler -> matrix
      const Eigen::Vector3d e = matrixToEuler(R, axes);
      EXPECT_GE(e[0], -1e-12);
      EXPECT_LE(e[0], kPi + 1e-12);
      EXPECT_TRUE(eulerToMatrix(e, axes).isApprox(R, 1e-10));
      // matrix -> quaternion (same rotation, up to sign)
      EXPECT_LT(angleBetween(matrixToQuaternion(R), q), 1e-7);
      EXPECT_TRUE(quaternionToMatrix(matrixToQuaternion(R)).isApprox(R, 1e-12));
      // quaternion -> axis-angle -> quaternion
      const Eigen::Vector3d rv = quaternionToRotationVector(q);
      EXPECT_LE(rv.norm(), kPi + 1e-12);
      const Eigen::Quaterniond back = axisAngleToQuaternion(rv, rv.norm());
      EXPECT_TRUE(quaternionToMatrix(back).isApprox(R, 1e-12));
    }
  }
}

TEST_F(RandomRotations, LogAndExpAreInverse) {
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond q = randomRotation();
    const Eigen::Vector3d v = quaternionLog(q);
    EXPECT_LE(v.norm(), kPi / 2 + 1e-12);  // w >= 0 representative: half angle <= pi/2
    const Eigen::Quaterniond e = quaternionExp(v);
    EXPECT_NEAR(e.norm(), 1.0, 1e-14);
    EXPECT_LT(angleBetween(e, q), 1e-7);
    EXPECT_NEAR(std::abs(e.dot(q)), 1.0, 1e-14);
    // log(-q) == log(q)
    EXPECT_TRUE(quaternionLog(Eigen::Quaterniond(-q.coeffs())).isApprox(v, 1e-14));
    // exp(log(exp(u))) == exp(u) for |u| < pi/2
    const Eigen::Vector3d u = randomVector(0.9);
    EXPECT_TRUE(quaternionLog(quaternionExp(u)).isApprox(u, 1e-13));
  }
  // Near identity: log q ~ vec(q), exp of zero is identity.
  EXPECT_EQ(quaternionExp(Eigen::Vector3d::Zero()).coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_TRUE(quaternionLog(Eigen::Quaterniond::Identity()).isZero(0.0));
  EXPECT_NEAR(quaternionLog(axisAngleToQuaternion(Eigen::Vector3d::UnitY(), 1e-9)).y(), 0.5e-9, 1e-20);
  // Known value: log of 90 degrees about z is (0, 0, pi/4).
  EXPECT_TRUE(quaternionLog(axisAngleToQuaternion(Eigen::Vector3d::UnitZ(), kPi / 2))
                  .isApprox(Eigen::Vector3d(0, 0, kPi / 4), 1e-15));
}

TEST_F(RandomRotations, SlerpEndpointsAndConstantAngularSpeed) {
  for (int i = 0; i < 100; ++i) {
    const Eigen::Quaterniond a = randomRotation(), b = randomRotation();
    EXPECT_LT(angleBetween(slerpShortest(a, b, 0.0), a), 1e-7);
    EXPECT_LT(angleBetween(slerpShortest(a, b, 1.0), b), 1e-7);
    const double total = angleBetween(a, b);
    for (double t : {0.25, 0.5, 0.8}) {
      const Eigen::Quaterniond q = slerpShortest(a, b, t);
      EXPECT_NEAR(q.norm(), 1.0, 1e-14);
      EXPECT_NEAR(angleBetween(a, q), t * total, 1e-9);
      EXPECT_NEAR(angleBetween(q, b), (1 - t) * total, 1e-9);
    }
  }
}

TEST(Rotation, SlerpTakesTheShortArcAcrossHemispheres) {
  // a: identity; b: 160 degrees about z, written with w < 0 (the other hemisphere:
  // the same rotation as -b). The short arc from a to b turns by 160 degrees
  // through +80 at t = 0.5, not by 200 degrees the other way.
  const Eigen::Quaterniond a = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond b160 = axisAngleToQuaternion(Eigen::Vector3d::UnitZ(), 160.0 * kPi / 180.0);
  const Eigen::Quaterniond bNeg(-b160.coeffs());
  ASSERT_LT(a.dot(bNeg), 0.0);
  const Eigen::Quaterniond mid = slerpShortest(a, bNeg, 0.5);
  const Eigen::Quaterniond expected = axisAngleToQuaternion(Eigen::Vector3d::UnitZ(), 80.0 * kPi / 180.0);
  EXPECT_LT(angleBetween(mid, expected), 1e-12);
  const Eigen::Vector3d x = mid * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(x.y(), x.x()), 80.0 * kPi / 180.0, 1e-12);
  // Same from the other side: a written with w < 0.
  const Eigen::Quaterniond mid2 = slerpShortest(Eigen::Quaterniond(-a.coeffs()), b160, 0.5);
  EXPECT_LT(angleBetween(mid2, expected), 1e-12);
  // Quarter: 40 degrees.
  EXPECT_LT(
      angleBetween(slerpShortest(a, bNeg, 0.25), axisAngleToQuaternion(Eigen::Vector3d::UnitZ(), 40.0 * kPi / 180.0)),
      1e-12);
}

TEST(Rotation, SlerpOfNearlyEqualRotationsIsStable) {
  const Eigen::Quaterniond a = axisAngleToQuaternion(Eigen::Vector3d::UnitX(), 0.3);
  const Eigen::Quaterniond b = axisAngleToQuaternion(Eigen::Vector3d::UnitX(), 0.3 + 1e-12);
  const Eigen::Quaterniond q = slerpShortest(a, b, 0.5);
  EXPECT_TRUE(q.coeffs().allFinite());
  EXPECT_LT(angleBetween(q, a), 1e-9);
}

TEST(Rotation, MarkleyAverageOfQAndMinusQIsQ) {
  const Eigen::Quaterniond q = axisAngleToQuaternion(Eigen::Vector3d(1, 2, 3), 1.1);
  const Eigen::Quaterniond avg = markleyAverage({q, Eigen::Quaterniond(-q.coeffs())}, {0.5, 0.5});
  EXPECT_LT(angleBetween(avg, q), 1e-7);
  EXPECT_GE(avg.w(), 0.0);
  EXPECT_NEAR(avg.norm(), 1.0, 1e-14);
}

TEST(Rotation, MarkleyAverageAboutOneAxisIsTheWeightedAngle) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, -1, 0.4).normalized();
  for (auto [a, b, w] : {std::tuple{0.0, 1.0, 0.3}, std::tuple{0.4, 1.2, 0.5}, std::tuple{-0.5, 0.5, 0.8}}) {
    const Eigen::Quaterniond qa = axisAngleToQuaternion(axis, a), qb = axisAngleToQuaternion(axis, b);
    const Eigen::Quaterniond avg = markleyAverage({qa, qb}, {1 - w, w});
    // Rotation about the same axis...
    const Eigen::Vector3d rv = quaternionToRotationVector(avg);
    EXPECT_NEAR(std::abs(rv.normalized().dot(axis)), 1.0, 1e-12);
    // ...by approximately the weighted angle (exact for equal weights; the
    // chordal mean differs from the arc mean by O(angle^3)).
    const double angle = rv.dot(axis);
    const double target = (1 - w) * a + w * b;
    EXPECT_NEAR(angle, target, w == 0.5 ? 1e-12 : 0.02) << a << " " << b << " " << w;
    // Exactly: the maximizer of sum_i w_i cos^2((angle - a_i) / 2), where the
    // derivative sum_i w_i sin(angle - a_i) vanishes.
    EXPECT_NEAR((1 - w) * std::sin(angle - a) + w * std::sin(angle - b), 0.0, 1e-12);
  }
}

TEST_F(RandomRotations, MarkleyAverageIsSignInvariantAndWeightScaleInvariant) {
  for (int i = 0; i < 30; ++i) {
    std::vector<Eigen::Quaterniond> qs, flipped;
    std::vector<double> ws, scaled;
    const Eigen::Quaterniond centre = randomRotation();
    std::uniform_real_distribution<double> u(0.1, 1.0);
    for (int k = 0; k < 5; ++k) {
      const Eigen::Quaterniond q = centre * quaternionExp(randomVector(0.3));
      qs.push_back(q);
      flipped.push_back(k % 2 ? Eigen::Quaterniond(-q.coeffs()) : q);
      ws.push_back(u(rng));
      scaled.push_back(3.0 * ws.back());
    }
    const Eigen::Quaterniond a = markleyAverage(qs, ws);
    EXPECT_LT(angleBetween(a, markleyAverage(flipped, ws)), 1e-7);
    EXPECT_LT(angleBetween(a, markleyAverage(qs, scaled)), 1e-7);
    // The average is close to the cluster it averages.
    EXPECT_LT(angleBetween(a, centre), 0.6);
    // The matrix overload agrees.
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    for (std::size_t k = 0; k < qs.size(); ++k) M += ws[k] * qs[k].coeffs() * qs[k].coeffs().transpose();
    EXPECT_LT(angleBetween(a, markleyAverage(M)), 1e-7);
  }
  // One rotation: itself; the result is in the w >= 0 hemisphere.
  const Eigen::Quaterniond q(-0.5, 0.5, 0.5, 0.5);
  const Eigen::Quaterniond one = markleyAverage({q}, {2.0});
  EXPECT_LT(angleBetween(one, q), 1e-7);
  EXPECT_GE(one.w(), 0.0);
}

TEST_F(RandomRotations, RigidTransformCompositionAndInverse) {
  for (int i = 0; i < 50; ++i) {
    const RigidTransform A{randomRotation(), randomVector(3)}, B{randomRotation(), randomVector(3)};
    const Eigen::Vector3d x = randomVector(2);
    EXPECT_TRUE((A * B).apply(x).isApprox(A.apply(B.apply(x)), 1e-12));
    EXPECT_TRUE(A.inverse().apply(A.apply(x)).isApprox(x, 1e-12));
    const Eigen::Vector4d h = A.matrix() * x.homogeneous();
    EXPECT_TRUE(h.head<3>().isApprox(A.apply(x), 1e-12));
    EXPECT_EQ(h[3], 1.0);
  }
}

TEST_F(RandomRotations, DualQuaternionRoundTripAndPointTransform) {
  for (int i = 0; i < 100; ++i) {
    const RigidTransform T{randomRotation(), randomVector(5)};
    const DualQuaternion d = DualQuaternion::fromRigid(T);
    // Unit dual quaternion: |real| = 1, real . dual = 0.
    EXPECT_NEAR(d.real.norm(), 1.0, 1e-14);
    EXPECT_NEAR(d.real.dot(d.dual), 0.0, 1e-13);
    const RigidTransform back = d.toRigid();
    EXPECT_LT(angleBetween(back.rotation, T.rotation), 1e-7);
    EXPECT_TRUE(back.translation.isApprox(T.translation, 1e-12));
    const Eigen::Vector3d x = randomVector(2);
    EXPECT_TRUE(d.transformPoint(x).isApprox(T.apply(x), 1e-12));
  }
  // Known value: pure translation (1, 2, 3): dual = (0, 0.5, 1, 1.5).
  const DualQuaternion t = DualQuaternion::fromRigid({Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 2, 3)});
  EXPECT_TRUE(t.dual.coeffs().isApprox(Eigen::Vector4d(0.5, 1, 1.5, 0), 1e-15));
}

TEST_F(RandomRotations, DualQuaternionNormalizedRestoresUnitConditions) {
  for (int i = 0; i < 50; ++i) {
    const RigidTransform T{randomRotation(), randomVector(5)};
    DualQuaternion d = DualQuaternion::fromRigid(T);
    // Scale it and perturb the dual part along the real part (what blending does).
    DualQuaternion blended;
    blended.real = Eigen::Quaterniond(2.5 * d.real.coeffs());
    blended.dual = Eigen::Quaterniond(2.5 * d.dual.coeffs() + 0.3 * d.real.coeffs());
    const DualQuaternion n = blended.normalized();
    EXPECT_NEAR(n.real.norm(), 1.0, 1e-14);
    EXPECT_NEAR(n.real.dot(n.dual), 0.0, 1e-13);
    const Eigen::Vector3d x = randomVector(2);
    EXPECT_TRUE(n.transformPoint(x).isApprox(T.apply(x), 1e-12));
  }
  // Blending two transforms (DQS of weights 0.5/0.5) about one axis: halfway.
  const DualQuaternion a = DualQuaternion::fromRigid({Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero()});
  const DualQuaternion b =
      DualQuaternion::fromRigid({axisAngleToQuaternion(Eigen::Vector3d::UnitZ(), kPi / 2), Eigen::Vector3d::Zero()});
  DualQuaternion sum;
  sum.real = Eigen::Quaterniond(0.5 * a.real.coeffs() + 0.5 * b.real.coeffs());
  sum.dual = Eigen::Quaterniond(0.5 * a.dual.coeffs() + 0.5 * b.dual.coeffs());
  const Eigen::Vector3d p = sum.normalized().transformPoint(Eigen::Vector3d::UnitX());
  EXPECT_TRUE(p.isApprox(Eigen::Vector3d(std::sqrt(0.5), std::sqrt(0.5), 0), 1e-14));
}
