#pragma once
// Deformer `cor`: skinning with optimized centers of rotation (Le & Hodgins,
// "Real-time Skeletal Skinning with Optimized Centers of Rotation", SIGGRAPH
// 2016).
//
// Inputs: rest mesh V (#V x 3), F (#F x 3), skeleton (K bones), weights W
// (#V x K). Output per frame: V' (#V x 3).
//
// bind (everything that does not depend on the pose):
//   1. Integration triangles: every triangle of F is bisected (in barycentric
//      coordinates, at the midpoint of the edge whose corner weights differ
//      most) until the corner weights across each edge differ by less than
//      `epsilon` in the L2 norm (the paper's subdivision), at most 12 levels
//      deep. A piece t has its area a_t, centroid c_t and weights w_t (the mean
//      of its corners' weights, linear in the triangle).
//   2. Per vertex i, the center of rotation
//        p*_i = sum_t s(w_i, w_t) a_t c_t / sum_t s(w_i, w_t) a_t,
//        s(w_p, w_v) = sum_{j<k} w_pj w_pk w_vj w_vk exp(-(w_pj w_vk - w_pk w_vj)^2 / sigma^2).
//      Only bone pairs that are non-zero in both rows contribute, so the pieces
//      are put in one bucket per bone pair (j, k) and vertex i visits only the
//      buckets of its own pairs; vertices with identical weight rows share one
//      center (rows are sorted and grouped). The cost is
//      sum over rows of the sizes of their pairs' buckets instead of #V x #T.
//      Within a bucket the pieces are sorted by decreasing mass w_tj w_tk a_t
//      and summed in chunks of 256, all the row's chunks in decreasing order of
//      the bound w_ij w_ik (chunk mass) (the exponential is <= 1); a row stops
//      when everything it has left is bounded by `tolerance` (10^-precision)
//      times its denominator so far, which moves its center by at most about
//      2 x tolerance x the mesh size. precision = 17 sums every term. The
//      kernel evaluates exp in 8 SIMD lanes (Taylor polynomial after range
//      reduction; ~1e-15 relative to std::exp).
// deform: per bone the unit quaternion of its rotation; per vertex
//        R_i = normalized sum_k w_ik s_ik r_k     (s_ik: the hemisphere signs
//              against the dominant bone, as in DQS; geometry/quaternion_blend.h)
//        t_i = LBS_i(p*_i) - R_i p*_i,   V'_i = R_i V_i + t_i,
//      computed as R_i (V_i - p*_i) + LBS_i(p*_i): one pass over the non-zeros.
//
// Vertices without a center follow LBS: those with a single bone (their bone
// rigidly, for which any center gives the same result) and those whose
// similarity sum is zero (no piece shares two of their bones with them, or
// the exponential underflowed for a tiny sigma). Both are counted.
//
// On real meshes: the integral runs over the whole mesh, not a neighborhood,
// so two body parts with the same pair of bones share their centers (the
// paper's assumption that a bone pair means one joint). Zero-area
// (degenerate) triangles contribute nothing; vertices in no triangle still
// get a center from the pieces with similar weights. Vertices without any
// weight follow the primary root (bindWeights; warned and counted).
//
// Parameters: sigma (paper 0.1), epsilon (paper 0.1), precision (9).
//
// Deviations from the paper: the truncation above (the paper sums every term);
// the subdivision is done per triangle (pieces of
// neighbouring triangles need not share edges, which does not matter for an
// integral) and is capped at 12 levels (4096 pieces per triangle) so a weight
// jump from 0 to 1 across one edge cannot make bind explode; negative weights
// are clamped to 0 inside the similarity (the paper assumes weights in
// [0, 1]); the pose's rigid bone transforms are used (for LBS of the center
// too): a stretching pose is warned about, as in DQS.
#include "skinning/geometry/quaternion_blend.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct CenterOfRotationOptions {
  double sigma = 0.1;       // width of the similarity kernel (paper: 0.1)
  double epsilon = 0.1;     // subdivision threshold on the L2 weight distance across an edge
  double tolerance = 1e-9;  // relative bound of the similarity terms skipped per center (0: none)
};

class OptimizedCentersOfRotation : public Deformer {
 public:
  // Throws Error for sigma or epsilon not positive and finite.
  explicit OptimizedCentersOfRotation(CenterOfRotationOptions options = {});

  // Throws Error if W is not #V x K or a triangle index is out of range;
  // Cancelled when progress returns false.
  void bind(const BindInput& input, const ProgressCallback& progress = {}) override;
  // Throws Error before bind() or for a pose with the wrong bone count.
  void deform(const SkeletonPose& pose, Eigen::MatrixXd& V) override;
  // "vertices with a center", "vertices without a center", "single-bone
  // vertices", "distinct weight rows", "integration triangles" (pieces
  // with two or more bones: the others contribute nothing), "bucket
  // entries" (piece-pair entries), "similarity terms" (kernel evaluations of
  // bind), "zero-weight vertices", "degenerate blends", "bind ms" (wall
  // clock), "bind cpu ms" (process CPU time during bind).
  Statistics statistics() const override;

  // #V x 3: p*_i, or the rest position for a vertex without a center.
  const Eigen::MatrixXd& centers() const { return centers_; }
  // #V: whether vertex i has a center.
  const std::vector<char>& hasCenter() const { return hasCenter_; }

  static DeformerInfo info();

 private:
  CenterOfRotationOptions options_;
  StretchWarning stretchWarning_;
  Eigen::MatrixXd rest_, centers_;  // #V x 3 each
  std::vector<char> hasCenter_;
  SparseWeights weights_;
  SparseWeightReport report_;
  BoneQuaternions quaternions_;  // per frame
  BoneMatrices matrices_;        // per frame: rigid [R | t] per bone
  int withCenter_ = 0, singleBone_ = 0, distinctRows_ = 0, degenerate_ = 0;
  long long pieces_ = 0, entries_ = 0, terms_ = 0;
  double bindMs_ = 0, bindCpuMs_ = 0;
  bool bound_ = false;
};

}  // namespace skinning::plugins
