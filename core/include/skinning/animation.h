#pragma once
// Skeletal animation: reference frames of per-bone relative rotations, sampled in
// time with SLERP, and forward kinematics to per-bone rigid transforms.
//
// Conventions (checked against the datasets, see docs/architecture.md):
// - pose.dmat: K*L rows of [x y z w], frame-major (rows 0..K-1 are reference frame
//   0). Each is the bone's rotation relative to its parent, about the bone's rest
//   head, in rest-pose coordinates.
// - rootpos.dmat: L rows, the world position of the primary root's head. The
//   world translation of frame l is rootpos[l] - restHead(primaryRoot); a file of
//   all zeros means "no translation".
// - FK: R_b = R_parent(b) * q_b, and x' = R_b (x - h_b) + X_parent(h_b) + world,
//   with X_parent the parent's rigid transform (identity for roots).
#include <algorithm>
#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "skinning/mesh.h"
#include "skinning/rotation.h"
#include "skinning/skeleton.h"

namespace skinning {

// The pose parameters P of one instant: per-bone relative rotations (unit) and
// the world translation of the whole skeleton.
struct PoseParameters {
  std::vector<Eigen::Quaterniond> local;  // K
  Eigen::Vector3d worldTranslation = Eigen::Vector3d::Zero();

  static PoseParameters rest(int boneCount);
};

// The result of forward kinematics; what deformers consume.
struct SkeletonPose {
  PoseParameters parameters;
  std::vector<RigidTransform> bones;  // K absolute transforms w.r.t. the rest pose
};

SkeletonPose forwardKinematics(const Skeleton& skeleton, const PoseParameters& parameters);

// Posed joint positions: heads and tails (K x 3 each) under the pose.
void posedBones(const Skeleton& skeleton, const SkeletonPose& pose, Eigen::MatrixXd& heads, Eigen::MatrixXd& tails);

// A triangle mesh of one cylinder per bone and one sphere per joint, for
// renderers without thick lines. radius is absolute (e.g. 1% of the mesh size).
Mesh skeletonMesh(const Eigen::MatrixXd& heads, const Eigen::MatrixXd& tails, double radius, int sides = 12);

// Reference frames as read from pose.dmat / rootpos.dmat.
class Animation {
 public:
  // L frames of K unit rotations (frame-major) and L world translations.
  Animation(int boneCount, std::vector<Eigen::Quaterniond> rotations, Eigen::MatrixXd worldTranslations);

  // Reads and validates both files: row counts (K*L rows, 4 columns; L rows, 3
  // columns), zero and non-finite quaternions (errors), non-unit ones (normalized
  // with one warning). rootposPath may be empty (no translation).
  static Animation load(const Skeleton& skeleton, const std::filesystem::path& posePath,
                        const std::filesystem::path& rootposPath);

  int boneCount() const { return boneCount_; }
  int frameCount() const { return frameCount_; }
  const Eigen::Quaterniond& rotation(int frame, int bone) const { return rotations_[frame * boneCount_ + bone]; }
  PoseParameters frame(int l) const;

  // Samples at time t for a total duration D: reference frame l sits at
  // t_l = l * D / (L - 1); between two frames each bone is SLERPed along the
  // shortest arc and the translation is interpolated linearly. t is clamped to
  // [0, D], or wrapped when loop is true. A single frame is constant in time.
  PoseParameters sample(double t, double duration, bool loop = false) const;
  // Duration for a given reference-frame rate (frames per second): (L - 1) / rate.
  double durationForFrameRate(double referenceFramesPerSecond) const;
  // What hosts use when the user gives none: 30 reference frames per second
  // (motion capture), but at least 2 seconds (short clips such as hand's 2 frames).
  double defaultDuration() const { return std::max(2.0, (frameCount_ - 1) / 30.0); }

 private:
  int boneCount_;
  int frameCount_;
  std::vector<Eigen::Quaterniond> rotations_;
  Eigen::MatrixXd worldTranslations_;  // L x 3
};

// Reads a single pose (K x 4 [x y z w], e.g. the example poses egJ.dmat) with the
// same validation as Animation::load; world translation zero.
PoseParameters loadPose(const Skeleton& skeleton, const std::filesystem::path& path);

}  // namespace skinning
