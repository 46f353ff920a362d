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
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skinning/mesh.h"
#include "skinning/rotation.h"
#include "skinning/skeleton.h"

namespace skinning {

// The pose parameters P of one instant, per bone b relative to its parent, in
// rest (bind) coordinates, about the bone's rest head h_b:
//   L_b(x) = h_b + t_b + q_b * S_b * (x - h_b)
// q_b a unit rotation, t_b the displacement of the head (a translating joint such
// as a hip; zero in the course's datasets), S_b a symmetric positive stretch
// (joints that scale; identity in the course's datasets). Forward kinematics
// composes X_b = X_parent(b) o L_b, X_root = L_root, then adds worldTranslation.
// `translation` and `stretch` are either empty (all zero / identity) or K long.
struct PoseParameters {
  std::vector<Eigen::Quaterniond> local;     // K
  std::vector<Eigen::Vector3d> translation;  // K or empty
  std::vector<Eigen::Matrix3d> stretch;      // K or empty
  Eigen::Vector3d worldTranslation = Eigen::Vector3d::Zero();

  static PoseParameters rest(int boneCount);
  // True when some stretch differs from the identity by more than `tolerance`.
  bool hasStretch(double tolerance = 1e-9) const;
};

// The result of forward kinematics; what deformers consume.
//   affine  K transforms X_b(x) = A x + c as [A | c], exactly what the pose does
//           (with stretch, A is not a rotation); linear blend skinning uses these.
//   bones   K rigid transforms: the rotation of the polar decomposition of A and
//           the translation that maps the rest head where X_b maps it. Equal to
//           `affine` when the pose has no stretch; rotation-based deformers (DQS,
//           per-face, context) use these, and warn when the pose stretches.
struct SkeletonPose {
  PoseParameters parameters;
  std::vector<RigidTransform> bones;
  std::vector<Eigen::Matrix<double, 3, 4>> affine;
  bool stretched = false;  // some bone's A is not a rotation
};

SkeletonPose forwardKinematics(const Skeleton& skeleton, const PoseParameters& parameters);

// For deformers that use only the rigid part of a pose (SkeletonPose::bones):
// warns once per instance, naming the deformer, when a pose stretches.
class StretchWarning {
 public:
  void check(const SkeletonPose& pose, const std::string& deformer);

 private:
  bool warned_ = false;
};

// Posed joint positions: heads and tails (K x 3 each) under the pose.
void posedBones(const Skeleton& skeleton, const SkeletonPose& pose, Eigen::MatrixXd& heads, Eigen::MatrixXd& tails);

// A triangle mesh of one cylinder per bone and one sphere per joint, for
// renderers without thick lines. radius is absolute (e.g. 1% of the mesh size).
Mesh skeletonMesh(const Eigen::MatrixXd& heads, const Eigen::MatrixXd& tails, double radius, int sides = 12);

// An animation that keeps its own time (clips imported from glTF, FBX, ...):
// poses at any instant in seconds, keys at non-uniform times.
class PoseClip {
 public:
  virtual ~PoseClip();
  virtual int boneCount() const = 0;
  // Seconds from the first key to the last (0 for a single key).
  virtual double duration() const = 0;
  // Sorted key times in seconds, relative to the first key (the first is 0).
  virtual std::vector<double> keyTimes() const = 0;
  // The pose at `seconds` from the first key; clamped to [0, duration()].
  virtual PoseParameters at(double seconds) const = 0;
  // How far apart two times may be and still be the same key: the rounding of the
  // key times as the file stores them (float32 in glTF and Assimp: about 1e-7 of
  // the largest key time); 0 for times that are exact. Hosts accept a time up to
  // this far beyond duration() as its end.
  virtual double timePrecision() const { return 0; }
};

// Course-format reference frames at their own key times (times.dmat, written by
// `skinning convert`): between two keys each bone is SLERPed along the shortest
// arc and the world translation interpolated linearly, as Animation::sample does
// for evenly spaced frames.
class KeyframeClip : public PoseClip {
 public:
  // rotations: K*L unit quaternions, frame-major; worldTranslations: L x 3;
  // times: L strictly increasing seconds (shifted so that the first is 0).
  // Throws Error on inconsistent sizes or unsorted, non-finite times.
  KeyframeClip(int boneCount, std::vector<Eigen::Quaterniond> rotations, Eigen::MatrixXd worldTranslations,
               std::vector<double> times);
  int boneCount() const override { return boneCount_; }
  double duration() const override { return times_.back(); }
  std::vector<double> keyTimes() const override { return times_; }
  PoseParameters at(double seconds) const override;

 private:
  int boneCount_;
  std::vector<Eigen::Quaterniond> rotations_;
  Eigen::MatrixXd worldTranslations_;
  std::vector<double> times_;
};

// Clips played one after another on one timeline (`--animation all`): part i
// starts where part i-1 ends, and a time on a boundary belongs to the later
// part. Every part must have the same bone count.
class ClipSequence : public PoseClip {
 public:
  explicit ClipSequence(std::vector<std::shared_ptr<const PoseClip>> parts);
  int boneCount() const override { return parts_.front()->boneCount(); }
  double duration() const override { return starts_.back() + parts_.back()->duration(); }
  std::vector<double> keyTimes() const override;
  PoseParameters at(double seconds) const override;
  double timePrecision() const override;
  const std::vector<std::shared_ptr<const PoseClip>>& parts() const { return parts_; }
  // Where part i starts on the sequence's timeline (seconds).
  double start(std::size_t i) const { return starts_[i]; }

 private:
  std::vector<std::shared_ptr<const PoseClip>> parts_;
  std::vector<double> starts_;
};

// An animation: reference frames as read from pose.dmat / rootpos.dmat (course
// format: no timing of their own), or an imported clip (PoseClip: its own key
// times). Hosts use both through the same calls.
class Animation {
 public:
  // L frames of K unit rotations (frame-major) and L world translations.
  Animation(int boneCount, std::vector<Eigen::Quaterniond> rotations, Eigen::MatrixXd worldTranslations);
  // An imported clip; its reference frames are its key times.
  explicit Animation(std::shared_ptr<const PoseClip> clip);

  // Reads and validates both files: row counts (K*L rows, 4 columns; L rows, 3
  // columns), zero and non-finite quaternions (errors), non-unit ones (normalized
  // with one warning). rootposPath may be empty (no translation).
  // timesPath (optional, may be empty): L x 1 key times in seconds, increasing;
  // with it the frames play at those times (a KeyframeClip) instead of evenly.
  static Animation load(const Skeleton& skeleton, const std::filesystem::path& posePath,
                        const std::filesystem::path& rootposPath, const std::filesystem::path& timesPath = {});

  int boneCount() const { return boneCount_; }
  int frameCount() const { return frameCount_; }
  const Eigen::Quaterniond& rotation(int frame, int bone) const { return rotations_[frame * boneCount_ + bone]; }
  PoseParameters frame(int l) const;

  // Samples at time t for a total duration D: reference frame l sits at
  // t_l = l * D / (L - 1); between two frames each bone is SLERPed along the
  // shortest arc and the translation is interpolated linearly. t is clamped to
  // [0, D], or wrapped when loop is true. A single frame is constant in time.
  // An imported clip is played at its own speed stretched to D: the clip's time
  // is t * clipDuration / D (so with D = defaultDuration(), t is the clip's time
  // in seconds from its first key), evaluated exactly by the clip.
  PoseParameters sample(double t, double duration, bool loop = false) const;
  // The imported clip, or nullptr for course-format reference frames.
  const PoseClip* clip() const { return clip_.get(); }
  const std::shared_ptr<const PoseClip>& sharedClip() const { return clip_; }
  // Duration for a given reference-frame rate (frames per second): (L - 1) / rate.
  double durationForFrameRate(double referenceFramesPerSecond) const;
  // What hosts use when the user gives none: an imported clip's own duration;
  // for reference frames 30 per second (motion capture), but at least 2 seconds
  // (short clips such as hand's 2 frames).
  double defaultDuration() const;
  // How far a time played over `duration` may lie outside [0, duration] and
  // still be its first or last key: the clip's timePrecision stretched to
  // `duration`; 0 for course frames.
  double timePrecision(double duration) const;

 private:
  int boneCount_;
  int frameCount_;
  std::vector<Eigen::Quaterniond> rotations_;
  Eigen::MatrixXd worldTranslations_;  // L x 3
  std::shared_ptr<const PoseClip> clip_;
  std::vector<double> keyTimes_;  // of clip_
};

// Reads a single pose (K x 4 [x y z w], e.g. the example poses egJ.dmat) with the
// same validation as Animation::load; world translation zero.
PoseParameters loadPose(const Skeleton& skeleton, const std::filesystem::path& path);

}  // namespace skinning
