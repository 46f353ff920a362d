#pragma once
// Deformer `deltamush`: Delta Mush (Mancewicz, Cutler, Mitchell, "Delta Mush:
// smoothing deformations while preserving detail", DigiPro 2014).
//
// Skinning with rigid or nearly rigid weights creases and pinches at the
// joints. Delta Mush smooths the skinned mesh, which removes the creases and
// the detail alike, and then puts the detail back: the difference between the
// rest mesh and its smoothed copy, stored in a local frame of the smoothed
// rest mesh, is added again in the same frame of the smoothed posed mesh.
//
//   bind:   W #V x K -> sparse rows (SparseWeights, optionally the `max-influences`
//                       largest, renormalized)
//           S         the explicit smoothing operator (skinning/geometry/smoothing.h),
//                     precomputed as compressed rows: `iterations` steps of
//                     x_i <- x_i + step (sum_j c_ij x_j / d_i - x_i), uniform or
//                     (clamped) cotangent c_ij
//           R~ = S^n R             the smoothed rest mesh (#V x 3)
//           F_i = [t_i, n_i x t_i, n_i]   per vertex a frame on R~: n_i the area-weighted
//                     normal, t_i the direction to a reference neighbour projected
//                     onto the tangent plane (the first neighbour that gives one)
//           delta_i = F_i^T (R_i - R~_i)   #V x 3, the detail in that frame
//   deform: P = LBS(W, pose)                eq. 3, affine bone transforms as `lbs`
//           P~ = S^n P, frames F'_i on P~ with the same reference neighbours
//           V'_i = P~_i + F'_i delta_i
//
// A frame costs O(nnz(W) + iterations * 2#E + #F): one sparse blend, the
// smoothing passes over the compressed rows and one pass over the faces for
// the normals. No allocation after the first frame.
//
// Exactness: at the rest pose LBS gives R (weights sum to 1), so P~ = R~, F' = F
// and V' = R. Under one rigid motion of all bones the smoothing (an affine
// combination per row) and the frames follow it, so V' is the moved rest mesh.
//
// Real meshes:
// - Loose parts smooth on their own (the operator has no edges between them).
// - A vertex in no triangle (or only in degenerate ones) has no neighbours that
//   smooth it: it stays at its LBS position and its delta is zero.
// - A vertex whose frame cannot be built (zero normal, every neighbour along
//   the normal, or a part smoothed down to a point: edges below 1e-7 of the
//   mesh size, e.g. a loose triangle after many steps), at bind or in a frame, carries its rest delta rotated by its
//   dominant bone instead (still exact at rest and under rigid motion).
//   Counted in "frameless vertices" (bind) and "degenerate frames" (last frame).
// - Vertices without weight follow the skeleton's primary root, as in `lbs`.
//
// Deviations from the paper: cotangent weights are clamped at zero (so a step
// never overshoots); the paper's frame uses one neighbour's edge as its
// tangent, as here, and leaves the choice of neighbour open: the first one (by
// index) that is not along the normal. Stretching joints: the LBS stage follows
// the full affine transforms, the frames are orthonormal (detail is rotated,
// not scaled).
#include "skinning/geometry/smoothing.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct DeltaMushOptions {
  int iterations = 20;  // smoothing steps, >= 0 (0: plain LBS)
  double step = 0.5;    // in (0, 1]
  SmoothingWeights weighting = SmoothingWeights::Uniform;
  int maxInfluences = 0;  // 0 keeps every non-zero weight
};

class DeltaMush : public Deformer {
 public:
  explicit DeltaMush(DeltaMushOptions options = {});  // Error for options out of range

  // Throws Error if W is not #V x K, for non-finite rest positions or weights,
  // or for faces with an index outside [0, #V). Reports progress; Cancelled.
  void bind(const BindInput& input, const ProgressCallback& progress = {}) override;
  // Throws Error before bind() or for a pose with the wrong bone count.
  void deform(const SkeletonPose& pose, Eigen::MatrixXd& V) override;
  // "influences per vertex", "zero-weight vertices", "frameless vertices",
  // "isolated vertices", "clamped cotangent edges", "degenerate frames",
  // "smoothing non-zeros", "bind ms".
  Statistics statistics() const override;

  static DeformerInfo info();

 private:
  DeltaMushOptions options_;
  SparseWeights weights_;
  SparseWeightReport report_;
  ExplicitSmoother smoother_;
  Eigen::MatrixXd rest_;        // #V x 3
  Eigen::MatrixXi faces_;       // #F x 3
  Eigen::MatrixXd delta_;       // #V x 3, in the frame (or world coordinates for frameless vertices)
  Eigen::MatrixXd restDelta_;   // #V x 3, R - R~ in world coordinates (fallback)
  std::vector<int> reference_;  // #V reference neighbour, -1 for frameless vertices
  // Per-frame buffers.
  BoneMatrices bones_;
  Eigen::MatrixXd skinned_, smoothed_, scratch_, normals_;
  double minLength2_ = 0;  // squared edge length below which a frame is not built
  int frameless_ = 0, isolated_ = 0, clamped_ = 0, degenerate_ = 0;
  Eigen::Index smoothingNonZeros_ = 0;
  double bindMs_ = 0;
  bool bound_ = false;
};

}  // namespace skinning::plugins
