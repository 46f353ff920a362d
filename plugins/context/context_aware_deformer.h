#pragma once
// Deformer `context`: context-aware skeletal deformation from example shapes
// (assignment section 8; Weber, Sorkine, Lipman and Gotsman 2007; the pose-space
// weights after Kurihara and Miyata 2004).
//
// Inputs at bind: the rest shape S_0 = (V_0, F), W #V x K, the handles, and J
// examples S_j = (V_j, F) with their poses P_j (K relative rotations each; a
// dataset's egJ.obj / egJ.dmat).
//
// Example weights a_j(P) (eq. 8): radial basis functions phi(d(P, P_t)) centred at
// the example poses, a(P) = Phi^-1 phi(P) with Phi_it = phi(d(P_i, P_t)), so that
// a_j(P_i) = delta_ij, then normalized to sum 1. The pose distance is built from
// per-bone geodesic angles theta_k = 2 acos |<q_k, q'_k>| (parameters choose the
// rotations compared and the kernel). With `include-rest` the rest pose joins the
// examples with no displacement: near the rest pose the method is plain skinning
// (and the rest pose gives the rest mesh).
//
// mode = vertex (8.1):
//   unpose: Vbar_j(i) = T_i(P_j)^-1 V_j(i), T_i the blended LBS transform of vertex i
//   nuance: delta_j = Vbar_j - V_0
//   deform: V'(i) = T_i(P) (V_0(i) + sum_j a_j(P) delta_j(i))                (eq. 7)
// mode = face-linear / face-polar (8.2):
//   unpose: per face, the example's deformation gradient D_jf (from S_0 to S_j)
//           rotated back by the blended face rotation R_f(P_j) (eq. 5), then Poisson
//           stitching (eq. 6) -> Sbar_j; T_jf = deformation gradient of Sbar_j
//   deform: R_f(P) sum_j a_j T_jf                                             (eq. 9)
//        or R_f(P) (+)_j a_j Q_jf  sum_j a_j S_jf,  T_jf = Q_jf S_jf (polar),
//           (+) the blend in log-quaternion space                              (eq. 10)
//           then Poisson stitching as in `perface`: every root's handle vertices
//           at T_root(P) (V_0 + sum_j a_j delta_j), loose components pinned by
//           their centroid where LBS puts their (example-corrected) vertices.
// Exactness: at P = P_j the vertex mode reproduces S_j up to round-off; the face
// modes up to the two stitching residuals (reported in statistics()), or exactly
// with `nuance=per-face` (T_jf taken before the stitching of Sbar_j).
#include "skinning/geometry/face_rotations.h"
#include "skinning/geometry/poisson_stitching.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct ContextOptions {
  enum class Mode { Vertex, FaceLinear, FacePolar };
  enum class Kernel { Gaussian, InverseMultiquadric, Multiquadric, Linear };
  enum class Distance { Geodesic, AbsoluteGeodesic, Chordal };
  // Face modes: where T_jf comes from. Stitched (section 8.2.2): the deformation
  // gradients of the stitched unposed shape Sbar_j; exact at P_j only up to the
  // stitching residuals. PerFace: the per-face unposed gradients R_f(P_j)^T D_jf
  // before stitching, which makes P_j reproduce S_j exactly.
  enum class Nuance { Stitched, PerFace };
  Mode mode = Mode::Vertex;
  Kernel kernel = Kernel::Gaussian;
  Distance distance = Distance::Geodesic;
  double width = 0.0;       // kernel width in radians; 0: the mean distance between the example poses
  bool includeRest = true;  // the rest pose as an extra example without displacement
  Nuance nuance = Nuance::Stitched;
};

class ContextAwareDeformer : public Deformer {
 public:
  explicit ContextAwareDeformer(ContextOptions options = {});

  // Throws Error without examples, for examples of the wrong size or bone count,
  // for W or handles of the wrong shape, and when the RBF matrix is singular
  // (two example poses at distance 0).
  void bind(const BindInput& input, const ProgressCallback& progress = {}) override;
  void deform(const SkeletonPose& pose, Eigen::MatrixXd& V) override;
  // The unposed examples Sbar_j (#V x 3 each, in the order of the examples).
  std::vector<Eigen::MatrixXd> unposedExamples() const override { return unposed_; }
  // "examples", "kernel width", "example reproduction error" (max over the
  // examples of the RMS distance to S_j after deforming to P_j, relative to the
  // bounding-box diagonal), "example reproduction max error" (the same, largest
  // vertex distance), "singular unposing transforms", "bind ms"; face modes add
  // "unposing residual" (largest over the examples), "stitching residual" (last
  // frame), "loose components pinned".
  Statistics statistics() const override;

  // The example weights a_j(P) of the last deform() (examples only, without the
  // rest pose), summing to 1 together with the rest pose's weight.
  const Eigen::VectorXd& exampleWeights() const { return weights_; }
  // a(P) for a pose, without deforming.
  Eigen::VectorXd exampleWeightsAt(const SkeletonPose& pose) const;

  static DeformerInfo info();

 private:
  StretchWarning stretchWarning_;  // rotation-based: uses the rigid part of scaling joints
  bool faceMode() const { return options_.mode != ContextOptions::Mode::Vertex; }
  double poseDistance(const SkeletonPose& a, const SkeletonPose& b) const;
  double kernel(double r) const;
  void computeWeights(const SkeletonPose& pose, Eigen::VectorXd& all) const;
  void bindFaceMode(const BindInput& input);
  void deformVertex(const SkeletonPose& pose, Eigen::MatrixXd& V);
  void deformFace(const SkeletonPose& pose, Eigen::MatrixXd& V);

  ContextOptions options_;
  Mesh rest_;
  SparseWeights sparse_;               // vertex mode (face modes keep theirs in blender_)
  std::vector<SkeletonPose> centres_;  // the RBF centres: [rest,] examples
  int offset_ = 0;                     // 1 if the rest pose is centre 0
  Eigen::MatrixXd rbfInverse_;         // Phi^-1
  double width_ = 0;
  // Vertex mode: displacements, #V x 3 per example.
  std::vector<Eigen::MatrixXd> delta_;
  std::vector<Eigen::MatrixXd> unposed_;
  // Face modes.
  FaceRotationBlender blender_;
  PoissonStitching stitching_;
  LbsCentroids centroids_;
  std::vector<int> fixedBone_;
  std::vector<Eigen::MatrixXd> fixedDelta_;  // per example: #fixed x 3
  std::vector<double> gradients_;            // linear: 9 per face per centre (face-major)
  std::vector<double> logRotations_;         // polar: 3 per face per centre
  std::vector<double> stretches_;            // polar: 6 per face per centre (xx yy zz xy xz yz)
  std::vector<Eigen::Quaterniond> faceRotations_;
  std::vector<Eigen::Matrix3d> targets_;
  Eigen::MatrixXd fixedPositions_, looseTargets_, X_;
  // Per frame.
  Eigen::VectorXd all_, weights_;  // a over all centres / over the examples
  Eigen::MatrixXd corrected_;      // vertex mode: V_0 + sum a_j delta_j
  BoneMatrices bones_;
  // Statistics.
  double unposingResidual_ = 0, reproductionRms_ = 0, reproductionMax_ = 0, bindMs_ = 0;
  int singular_ = 0;
  bool bound_ = false, deformed_ = false;
};

}  // namespace skinning::plugins
