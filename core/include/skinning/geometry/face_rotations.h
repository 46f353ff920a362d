#pragma once
// Per-face blended rotations (assignment section 7.1, eq. 5; Markley et al. 2007):
//
//   q_f = argmax_{|q| = 1} q^T M_f q,   M_f = sum_k h_k(f) q_k q_k^T,
//
// q_k the absolute rotation of bone k, h_k(f) the per-face weights: the mean of
// the weights of the face's three vertices (faceWeights() in character.h). Used
// by `perface` and by the per-face modes of `context`.
//
// Per frame, without a 4 x 4 eigen-decomposition per face:
//   1. M_v = sum_k w_ik q_k q_k^T per vertex over the sparse weights (10 unique
//      entries; #V rows instead of #F: h is the mean of vertex weights, so M_f is
//      the mean of its vertices' M_v -- exactly),
//   2. M_f = (M_a + M_b + M_c) / 3,
//   3. the dominant eigenvector of M_f (positive semi-definite) -- for a face
//      whose vertices follow one bone only, that bone's q -- by power
//      iteration warm-started at the face's dominant bone's quaternion, squaring
//      the matrix every few steps so slow cases converge fast too; the result
//      is accepted when its Rayleigh quotient is at least half the trace (then
//      it is certainly the largest eigenvalue), otherwise -- or if it has not
//      converged in time -- Eigen's SelfAdjointEigenSolver decides.
// The result agrees with markleyAverage() (rotation.h) to ~1e-12 wherever the
// largest eigenvalue is simple (it is not unique otherwise).
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "skinning/geometry/sparse_weights.h"

namespace skinning {

// Unit eigenvector of the largest eigenvalue of the symmetric positive
// semi-definite M, by power iteration from `start` (normalized here), certified
// or replaced by the eigen-solver as described above. iterations (optional)
// receives the number of matrix-vector products, or -1 when the fallback
// eigen-solver was used.
// The sign of the result is unspecified.
Eigen::Vector4d dominantEigenvector(const Eigen::Matrix4d& M, const Eigen::Vector4d& start, int* iterations = nullptr);

class FaceRotationBlender {
 public:
  // F #F x 3 triangles over the vertices of W (#V rows, K bones); W is kept.
  // Throws Error for a face index outside [0, #V).
  void bind(const Eigen::MatrixXi& F, SparseWeights W);

  // bones: K absolute bone transforms (only the rotations are used).
  // faceRotations: resized to #F; unit quaternions with w >= 0.
  void blend(const std::vector<RigidTransform>& bones, std::vector<Eigen::Quaterniond>& faceRotations);

  Eigen::Index faceCount() const { return F_.rows(); }
  const SparseWeights& weights() const { return W_; }
  // The bone with the largest h_k(f) of each face (#F).
  const std::vector<int>& dominantBones() const { return dominant_; }
  // Of the last blend(): mean matrix-vector products per face (over the faces
  // that need the iteration), and the number of faces that needed the fallback
  // eigen-solver. Faces whose vertices all follow a single bone (inside a
  // handle) take that bone's rotation directly.
  double meanIterations() const { return meanIterations_; }
  int fallbacks() const { return fallbacks_; }
  int singleBoneFaces() const { return singleBoneFaces_; }

 private:
  Eigen::MatrixXi F_;
  SparseWeights W_;
  std::vector<int> dominant_;
  std::vector<unsigned char> single_;  // faces whose three vertices follow one bone only
  std::vector<PackedRow> boneTable_;   // K: unique entries of q_k q_k^T
  std::vector<double> quaternions_;    // 4 K: q_k (warm starts)
  std::vector<double> vertexTable_;    // 12 #V: M_v
  double meanIterations_ = 0;
  int fallbacks_ = 0;
  int singleBoneFaces_ = 0;
};

}  // namespace skinning
