#include "skinning/bone_posing.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "skinning/error.h"

namespace skinning {
namespace {

double radians(double degrees) { return degrees * M_PI / 180.0; }

void checkBone(const Skeleton& skeleton, int bone) {
  if (bone < 0 || bone >= skeleton.boneCount())
    throw Error("bone " + std::to_string(bone) + " does not exist (the skeleton has " +
                std::to_string(skeleton.boneCount()) + " bones)");
}

}  // namespace

BoneAxes boneAxes(const Skeleton& skeleton, int bone) {
  checkBone(skeleton, bone);
  Eigen::Vector3d twist = (skeleton.tails().row(bone) - skeleton.heads().row(bone)).transpose();
  twist = twist.norm() > 0 ? twist.normalized() : Eigen::Vector3d::UnitY();
  Eigen::Index up = 0;
  twist.cwiseAbs().minCoeff(&up);
  const Eigen::Vector3d bend = twist.cross(Eigen::Vector3d::Unit(up)).normalized();
  return {twist, bend, twist.cross(bend)};
}

Eigen::Quaterniond boneRotation(const Skeleton& skeleton, int bone, const BoneRotation& angles) {
  const BoneAxes axes = boneAxes(skeleton, bone);
  return (Eigen::AngleAxisd(radians(angles.twist), axes.twist) * Eigen::AngleAxisd(radians(angles.bend), axes.bend) *
          Eigen::AngleAxisd(radians(angles.side), axes.side))
      .normalized();
}

BoneRotation boneAngles(const Skeleton& skeleton, int bone, const Eigen::Quaterniond& q) {
  const BoneAxes axes = boneAxes(skeleton, bone);
  // boneRotation is B Rx(twist) Ry(bend) Rz(side) B^T with B = [twist bend side].
  Eigen::Matrix3d B;
  B << axes.twist, axes.bend, axes.side;
  const Eigen::Vector3d a = matrixToEuler(B.transpose() * q.normalized().toRotationMatrix() * B, "XYZ") * 180.0 / M_PI;
  // Rx(a) Ry(b) Rz(c) = Rx(a + 180) Ry(180 - b) Rz(c + 180): of the two, the smaller angles.
  auto wrap = [](double degrees) { return degrees > 180 ? degrees - 360 : degrees <= -180 ? degrees + 360 : degrees; };
  const Eigen::Vector3d other(wrap(a(0) + 180), wrap(180 - a(1)), wrap(a(2) + 180));
  const Eigen::Vector3d& best = other.cwiseAbs().sum() < a.cwiseAbs().sum() ? other : a;
  return {best(0), best(1), best(2)};
}

void applyBoneRotations(const Skeleton& skeleton, const std::vector<BoneRotation>& edits, PoseParameters& parameters) {
  if (edits.empty()) return;
  const int K = skeleton.boneCount();
  if (static_cast<int>(edits.size()) != K || static_cast<int>(parameters.local.size()) != K)
    throw Error("bone rotations: " + std::to_string(edits.size()) + " edits and " +
                std::to_string(parameters.local.size()) + " pose rotations for " + std::to_string(K) + " bones");
  for (int b = 0; b < K; ++b)
    if (!edits[b].isIdentity())
      parameters.local[b] = (parameters.local[b] * boneRotation(skeleton, b, edits[b])).normalized();
}

PoseParameters stressPose(const Skeleton& skeleton, int bone, double s, double maxTwist, double maxBend) {
  checkBone(skeleton, bone);
  s = std::clamp(s, 0.0, 1.0);
  BoneRotation angles;
  if (s <= 0.5) {
    angles.twist = maxTwist * (s / 0.5);
  } else {
    const double u = (s - 0.5) / 0.5;
    angles.twist = maxTwist * (1.0 - u);
    angles.bend = maxBend * u;
  }
  std::vector<BoneRotation> edits(static_cast<std::size_t>(skeleton.boneCount()));
  edits[static_cast<std::size_t>(bone)] = angles;
  PoseParameters parameters = PoseParameters::rest(skeleton.boneCount());
  applyBoneRotations(skeleton, edits, parameters);
  return parameters;
}

}  // namespace skinning
