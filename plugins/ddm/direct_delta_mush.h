#pragma once
// Deformer `ddm`: Direct Delta Mush (Le & Lewis, "Direct Delta Mush Skinning
// and Variants", SIGGRAPH 2019), the variant libigl implements
// (igl::direct_delta_mush_precomputation): the paper's full 4 x 4 form
// ("variant 0") with its translation regularization (alpha, kappa).
//
// Delta Mush smooths the skinned mesh every frame. The paper shows that the
// whole pipeline (LBS, smoothing, local frame, delta) can be folded into one
// per-vertex least-squares rigid fit whose data are linear in the bone
// matrices, so the smoothing moves to bind time:
//
//   bind:   u_k = [R_k; 1]                    homogeneous rest position (4)
//           B   = ((D + lambda K)^-1 D)^p     implicit smoothing (skinning/geometry/smoothing.h),
//                                             applied by p sparse solves (SparseCholesky)
//           Psi_ij = sum_k B_ik w_kj u_k u_k^T   4 x 4 symmetric, per vertex i and bone j
//           w'_ij  = (((D + kappa K)^-1 D)^p W)_ij  the weights smoothed with kappa
//           p_i    = smoothed rest position (= sum_j Psi_ij's translation column, as sum_j w_kj = 1)
//           P_i    = [p_i p_i^T, p_i; p_i^T, 1]
//           Omega_ij = (1 - alpha) Psi_ij + alpha w'_ij P_i     (10 numbers each)
//   deform: M_j = [R_j | t_j]                 the bones' rigid transforms (3 x 4)
//           [Q_i | q_i] = sum_j M_j Omega_ij / s_i,  s_i = sum_j Omega_ij(4,4)
//           p^_i = (sum_j Omega_ij(1:3,4)) / s_i      constant per vertex
//           R_i = polar rotation of Q_i - q_i p^_i^T  (3 x 3 SVD, reflection removed)
//           V'_i = q_i + R_i (R_i_rest - p^_i)        (= R_i u_i + t_i, t_i = q_i - R_i p^_i)
//
// A frame costs O(48 nnz(Omega) + #V x (one 3 x 3 SVD)), independent of p.
//
// Sparsity: B is dense in theory (an inverse); Omega_ij is kept only where the
// smoothed weight (Psi_ij(4,4) or w'_ij) exceeds `omega-threshold`; the
// statistic "omegas per vertex" says how many bones a vertex keeps. Dropping
// bones keeps the rest pose and rigid motions exact (the fit stays a proper
// weighted covariance), it only perturbs poses by about the dropped weight.
//
// Exactness: at rest Q_i - q_i p^_i^T is a (symmetric, positive semi-definite)
// covariance, so R_i = I and V' = R; under one rigid motion [R | t] of all bones
// it is R times that covariance, so R_i = R, V' = R R_i_rest + t.
//
// Parameters: p (smoothing iterations; 0 gives LBS with rigid bone transforms),
// lambda (rotation smoothing step), kappa (translation smoothing step; the
// paper and libigl ask for kappa < lambda; allowed here but not useful),
// alpha in [0, 1) (blend towards the translation term), weighting (uniform or
// clamped cotangent edge weights), omega-threshold, max-influences (of the
// input weights, before smoothing: max-influences=1 gives the paper's rigid-weights test).
//
// Real meshes:
// - Loose parts smooth on their own (no edges between components).
// - A vertex in no triangle: B leaves it alone, its covariance is zero and it
//   follows its LBS position (q_i).
// - Weights: as `lbs` (zero rows follow the primary root).
// - Stretching joints: only the rigid part of the pose is used (warned once).
//
// Deviations: libigl forms Psi with the explicit (I - lambda L D^-1)^p, which
// needs lambda <= 1; this plugin uses the paper's implicit (I + lambda L)^-p
// form as sparse solves (any lambda > 0). Cotangent weights are clamped at 0
// (smoothing.h), so B and the smoothed weights are non-negative. The polar
// step removes reflections (det R = +1), which libigl does not.
#include <vector>

#include "skinning/geometry/smoothing.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct DirectDeltaMushOptions {
  int iterations = 20;  // p >= 0
  double lambda = 3.0;  // > 0
  double kappa = 1.0;   // >= 0 (0: w' = w)
  double alpha = 0.0;   // [0, 1)
  SmoothingWeights weighting = SmoothingWeights::Cotangent;
  double omegaThreshold = 1e-4;  // smoothed weight below which Omega_ij is dropped, >= 0
  int maxInfluences = 0;         // of the input weights, before smoothing (0 keeps all)
};

class DirectDeltaMush : public Deformer {
 public:
  explicit DirectDeltaMush(DirectDeltaMushOptions options = {});  // Error for options out of range

  // Throws Error if W is not #V x K, for non-finite rest positions or weights,
  // or bad faces. Reports progress per group of bones; Cancelled.
  void bind(const BindInput& input, const ProgressCallback& progress = {}) override;
  // Throws Error before bind() or for a pose with the wrong bone count.
  void deform(const SkeletonPose& pose, Eigen::MatrixXd& V) override;
  // "omegas per vertex", "max omegas per vertex", "dropped weight" (largest
  // smoothed weight sum a vertex lost to the threshold), "isolated vertices",
  // "clamped cotangent edges", "zero-weight vertices", "bind ms".
  Statistics statistics() const override;

  static DeformerInfo info();

  // Vertex i's Omega_ij, as (bone, 10 numbers: upper triangle row by row of the
  // 4 x 4 matrix) pairs; for tests.
  int omegaCount(Eigen::Index i) const { return start_[i + 1] - start_[i]; }

 private:
  StretchWarning stretchWarning_;
  DirectDeltaMushOptions options_;
  std::vector<int> start_{0};    // #V + 1
  std::vector<int> bone_;        // nnz
  std::vector<double> omega_;    // 10 per non-zero
  Eigen::MatrixXd offset_;       // #V x 3, R_i_rest - p^_i
  Eigen::VectorXd inverseMass_;  // #V, 1 / s_i
  Eigen::MatrixXd centroid_;     // #V x 3, p^_i
  BoneMatrices bones_;           // per frame
  int boneCount_ = 0;
  int isolated_ = 0, clamped_ = 0, zeroWeight_ = 0, maxPerVertex_ = 0;
  double droppedWeight_ = 0, bindMs_ = 0;
  bool bound_ = false;
};

}  // namespace skinning::plugins
