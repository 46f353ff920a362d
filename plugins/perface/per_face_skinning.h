#pragma once
// Deformer `perface`: per-face blend skinning with Poisson stitching (assignment
// section 7, eqs. 5 and 6).
//
//   bind:   W #V x K -> sparse weights; per-face weights h_k(f) (mean of the
//           face's vertex weights); the Poisson system over the rest shape with
//           the handle vertices of every root bone fixed, factored once
//           (core/geometry/poisson_stitching.h).
//   deform: q_f = Markley average of the bones' absolute rotations with weights
//           h_k(f) (eq. 5, core/geometry/face_rotations.h); then the vertex
//           positions whose face gradients best match R(q_f) (eq. 6), with each
//           root's handle vertices at their rest positions under that root's
//           transform, so root motion and rotation carry the mesh.
//
// A mesh component without any root-handle vertex (a loose part) has no
// position of its own in eq. 6; it is pinned by its area-weighted centroid,
// placed where linear blend skinning puts it, so it moves with its bones.
// The output is one vertex array over the rest triangulation: connected by
// construction.
#include "skinning/geometry/face_rotations.h"
#include "skinning/geometry/poisson_stitching.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

class PerFaceSkinning : public Deformer {
 public:
  // Throws Error if W is not #V x K or the handles are not #V entries in [-1, K).
  void bind(const BindInput& input, const ProgressCallback& progress = {}) override;
  // Throws Error before bind() or for a pose with the wrong bone count.
  void deform(const SkeletonPose& pose, Eigen::MatrixXd& V) override;
  // "fixed vertices", "loose components pinned", "degenerate faces", "free
  // vertices", "factor ms", "bind ms", and of the last frame "stitching
  // residual" (relative, see PoissonStitching::relativeResidual), "power
  // iterations per face", "eigen-solver fallbacks".
  Statistics statistics() const override;

  // The per-face rotations q_f of the last deform() (#F unit quaternions).
  const std::vector<Eigen::Quaterniond>& faceRotations() const { return faceRotations_; }
  const PoissonStitching& stitching() const { return stitching_; }

  static DeformerInfo info();

 private:
  StretchWarning stretchWarning_;  // rotation-based: uses the rigid part of scaling joints
  Eigen::MatrixXd fixedRest_;      // #fixed x 3: the fixed vertices' rest positions
  FaceRotationBlender blender_;
  PoissonStitching stitching_;
  LbsCentroids centroids_;
  std::vector<int> fixedBone_;  // per fixed vertex: its root bone
  // Per-frame buffers, sized by the first deform() and kept.
  std::vector<Eigen::Quaterniond> faceRotations_;
  std::vector<Eigen::Matrix3d> targets_;  // #F rotation matrices
  Eigen::MatrixXd fixedPositions_, looseTargets_, X_;
  double bindMs_ = 0;
  bool bound_ = false, deformed_ = false;
};

}  // namespace skinning::plugins
