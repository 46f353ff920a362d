#pragma once
// Laplacian smoothing of per-vertex quantities on a triangle mesh: the operator
// shared by the Delta Mush deformers (plugins deltamush and ddm).
//
// Both smooth with the same weighted graph of the mesh's edges:
//
//   c_ij >= 0   symmetric edge weight: 1 (uniform) or (cot a_ij + cot b_ij) / 2
//               (cotangent, clamped at 0, see below)
//   d_i         sum_j c_ij, the weighted degree
//   K = D - C   the graph Laplacian (symmetric, positive semi-definite, rows sum to 0)
//
// and two smoothing steps built on it, for a field X (#V x m):
//
//   explicit:  X_i <- X_i + step (sum_j c_ij X_j / d_i - X_i)          (Delta Mush)
//   implicit:  X   <- (D + step K)^-1 D X                              (Direct Delta Mush)
//
// Both keep constant fields constant, so they commute with affine maps of the
// positions (a rigidly moved mesh smooths to the rigidly moved smoothed mesh),
// and they act on each connected component separately.
//
// Real meshes:
// - Cotangent weights of obtuse triangles can be negative. They are clamped at
//   0, so the explicit step (step in (0, 1]) is a convex combination and never
//   overshoots, and K stays a graph Laplacian (D + step K is an M-matrix: the
//   implicit smoothing of non-negative weights stays non-negative). Counted in
//   clampedEdges. This deviates from the raw cotangent Laplacian on purpose.
// - Degenerate triangles (laplacian.h's test) give no cotangent weight; their
//   edges still get the uniform weight under `Uniform`.
// - A vertex without weighted edges (in no triangle, or only in degenerate
//   ones) is left unchanged by both steps (d_i is taken as 1 in D of the
//   implicit step). Counted in isolatedVertices.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "skinning/geometry/sparse_cholesky.h"

namespace skinning {

enum class SmoothingWeights { Uniform, Cotangent };

// "uniform" or "cotangent"; Error naming `who` otherwise.
SmoothingWeights smoothingWeightsFromName(const std::string& name, const std::string& who);
const char* toString(SmoothingWeights weights);

// The weighted edge graph above, in compressed rows (CSR).
struct SmoothingGraph {
  std::vector<int> start{0};   // #V + 1 row starts
  std::vector<int> neighbour;  // the neighbours j of vertex i in [start[i], start[i+1]), sorted
  std::vector<double> weight;  // c_ij, same layout (symmetric: c_ij == c_ji)
  Eigen::VectorXd degree;      // #V, d_i = sum_j c_ij (0 for an isolated vertex)
  int degenerateFaces = 0;     // triangles without cotangent weights
  int clampedEdges = 0;        // cotangent weights < 0 set to 0
  int isolatedVertices = 0;    // d_i == 0

  Eigen::Index vertexCount() const { return static_cast<Eigen::Index>(start.size()) - 1; }
  Eigen::Index edgeEntries() const { return static_cast<Eigen::Index>(neighbour.size()); }  // 2 #E
  // K = D - C, #V x #V.
  Eigen::SparseMatrix<double> laplacian() const;
};

// V #V x 3 rest positions, F #F x 3 triangles. Throws Error (naming `who`) for
// a V that is not #V x 3, an F that is not #F x 3, an index outside [0, #V),
// or non-finite positions.
SmoothingGraph smoothingGraph(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, SmoothingWeights weights,
                              const std::string& who);

// The explicit step, precomputed as normalized rows a_ij = step c_ij / d_i and
// a diagonal 1 - step (1 for isolated vertices). O(2 #E + #V) per iteration;
// no allocation once the buffers have the right size.
class ExplicitSmoother {
 public:
  ExplicitSmoother() = default;
  // step in (0, 1] keeps the step convex; Error (naming `who`) otherwise.
  ExplicitSmoother(const SmoothingGraph& graph, double step, const std::string& who);

  // out = (iterations explicit steps of) X, X and out #V x 3 (out resized;
  // scratch is a second buffer of the same size). X must not alias out or scratch.
  void smooth(const Eigen::MatrixXd& X, int iterations, Eigen::MatrixXd& out, Eigen::MatrixXd& scratch) const;
  // One step: out = S X for #V x 3 X (out must not alias X).
  void step(const Eigen::MatrixXd& X, Eigen::MatrixXd& out) const;

  Eigen::Index vertexCount() const { return static_cast<Eigen::Index>(start_.size()) - 1; }

 private:
  std::vector<int> start_{0}, neighbour_;
  std::vector<double> weight_;    // step c_ij / d_i
  std::vector<double> diagonal_;  // 1 - step (or 1)
};

// The implicit step, with D + step K factored once (SparseCholesky).
class ImplicitSmoother {
 public:
  ImplicitSmoother() = default;
  // step > 0 (Error naming `who` otherwise; also if the factorization fails).
  ImplicitSmoother(const SmoothingGraph& graph, double step, const std::string& who);

  // X (#V x m) <- (D + step K)^-p D X, p = iterations.
  void smooth(Eigen::MatrixXd& X, int iterations) const;

  Eigen::Index vertexCount() const { return mass_.size(); }

 private:
  Eigen::VectorXd mass_;  // D with 1 for isolated vertices
  SparseCholesky solver_;
};

}  // namespace skinning
