#pragma once
// Poisson stitching (assignment section 7.2, eq. 6): the vertex positions whose
// per-face gradients best match given per-face 3 x 3 target matrices T_f, in
// the area-weighted least-squares sense,
//
//   min_X  sum_f A_f || X^T G_f - T_f P_f ||_F^2,
//
// with, for each face f of the rest shape S_0: A_f its area, G_f = [g_0 g_1 g_2]^T
// the gradients of its three hat functions (g_i = n x e_i / (2 A_f), e_i the edge
// opposite vertex i) and P_f the projector onto its plane (only the tangential
// part of T_f can be matched). The normal equations are
//
//   (G^T A G) X = G^T A T,    G^T A G = -L (cotangent Laplacian, laplacian.h),
//
// one matrix for all frames and all three coordinates: it is factored once in
// bind(), and a frame only assembles the right-hand side (27 multiply-adds per
// face) and back-substitutes three columns.
//
// Translation is free, so each connected component needs something that holds
// it: vertices with prescribed positions (`fixed`, e.g. the root bone's handle),
// or, for a component without any (a loose part: an eye, a button), a target
// for its area-weighted centroid. Such a component is solved with one of its
// vertices held (any vertex gives a minimizer; they differ by a translation)
// and then translated so its centroid lands on the target: the exact minimizer
// under that centroid constraint, with the system still sparse and SPD.
//
// Faces the cotangent Laplacian skips as degenerate (laplacian.h) are left out
// of the energy and of the components.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "skinning/geometry/sparse_cholesky.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/mesh.h"

namespace skinning {

class PoissonStitching {
 public:
  // A connected component (over the non-degenerate faces) without fixed vertex.
  struct LooseComponent {
    std::vector<int> vertices;
    std::vector<double> weights;  // per vertex, summing to 1: barycentric vertex area / component
                                  // area (uniform if the component has no area)
    int anchor = -1;              // the vertex held during the solve
  };

  // rest: S_0 (V #V x 3, F #F x 3). fixed: the vertices prescribed every frame,
  // distinct, in [0, #V). Throws Error for invalid indices and if the
  // factorization fails.
  void bind(const Mesh& rest, const std::vector<int>& fixed);

  // targets: #F matrices T_f. fixedPositions: #fixed x 3, row r for fixed[r].
  // looseCentroids: #loose x 3, the centroid targets. X: resized to #V x 3.
  void solve(const std::vector<Eigen::Matrix3d>& targets, const Eigen::MatrixXd& fixedPositions,
             const Eigen::MatrixXd& looseCentroids, Eigen::MatrixXd& X);

  // sqrt(sum_f A_f ||X^T G_f - T_f P_f||^2 / sum_f A_f ||T_f P_f||^2): 0 when the
  // targets are compatible (the gradients of one mesh), the mismatch otherwise.
  double relativeResidual(const std::vector<Eigen::Matrix3d>& targets, const Eigen::MatrixXd& X) const;

  // Area-weighted centroid of loose component c of X.
  Eigen::Vector3d centroid(int c, const Eigen::MatrixXd& X) const;

  const std::vector<int>& fixedVertices() const { return fixed_; }
  const std::vector<LooseComponent>& looseComponents() const { return loose_; }
  Eigen::Index vertexCount() const { return vertexIndex_.size(); }
  Eigen::Index faceCount() const { return F_.rows(); }
  int degenerateFaces() const { return degenerate_; }
  Eigen::Index freeVertexCount() const { return Aff_.rows(); }
  double factorMilliseconds() const { return factorMs_; }
  double factorNonZeros() const { return cholesky_.factorNonZeros(); }
  // The factorization of A_ff: its ordering and the times of its two phases.
  const SparseCholesky& factorization() const { return cholesky_; }

 private:
  Eigen::MatrixXi F_;
  std::vector<int> fixed_;
  std::vector<LooseComponent> loose_;
  Eigen::VectorXi vertexIndex_;    // #V: free row, or -1 - (column in the held block)
  std::vector<int> freeVertices_;  // free row -> vertex
  Eigen::SparseMatrix<double> Aff_, Afc_;
  SparseCholesky cholesky_;
  std::vector<int> rowStart_, corners_;  // per free row, its corners 3 f + c (face order): #free + 1, 3 #F
  std::vector<double> scaledGradients_;  // 9 per face: A_f g_0, A_f g_1, A_f g_2 (zero if degenerate)
  std::vector<double> normals_;          // 3 per face: unit normal of the rest face
  Eigen::VectorXd areas_;                // #F, 0 for degenerate faces
  Eigen::MatrixXd B_, held_;             // per-frame buffers: #free x 3, #held x 3
  int degenerate_ = 0;
  double factorMs_ = 0;
};

// Deformation gradient of each face from the rest shape to U (#V x 3, same F):
// D_f = [e1' e2' n'] [e1 e2 n]^-1, with e1, e2 two edges and n = (e1 x e2) /
// sqrt(|e1 x e2|) (the fourth vertex of Sumner and Popovic 2004), so D_f is a
// full 3 x 3 matrix whose normal column follows the face. Degenerate faces get
// the identity. out: #F matrices.
void faceDeformationGradients(const Mesh& rest, const Eigen::MatrixXd& U, std::vector<Eigen::Matrix3d>& out);

// The vertices that eq. (6) fixes for a skeleton: the handle vertices of every
// root bone (a bone without parent; not necessarily bone 0). handles: #V, bone
// index or -1. rootOf (optional) receives the root bone of each returned vertex.
// Throws Error (prefixed by `who`) for handles of the wrong size or with an
// index outside [-1, K); warns about roots without handle vertices.
std::vector<int> rootHandleVertices(const Skeleton& skeleton, const Eigen::VectorXi& handles, Eigen::Index vertexCount,
                                    const std::string& who, std::vector<int>* rootOf = nullptr);

// Where linear blend skinning puts the centroid of each loose component, the
// target that pins it:
//   c(P) = sum_i a_i sum_k w_ik (R_k p_i + t_k) = sum_k (R_k m_k + s_k t_k),
//   m_k = sum_i a_i w_ik p_i,  s_k = sum_i a_i w_ik,
// precomputed, so a frame costs O(K) per component. Displacement fields D_j can
// be added (context-aware deformation): evaluate() then blends the points
// p_i + sum_j c_j D_j(i).
class LbsCentroids {
 public:
  // points: #V x 3, usually the rest positions.
  void bind(const std::vector<PoissonStitching::LooseComponent>& components, const SparseWeights& W,
            const Eigen::MatrixXd& points);
  void addDisplacement(const Eigen::MatrixXd& D);  // #V x 3
  int displacementCount() const { return displacements_; }
  // bones: K transforms; coefficients: displacementCount() values (or nullptr
  // when there are none). out: #components x 3.
  void evaluate(const std::vector<RigidTransform>& bones, const double* coefficients, Eigen::MatrixXd& out) const;

 private:
  struct Term {
    int vertex, slot;  // slot: index into Moments::bones
    double weight;     // a_i w_ik
  };
  struct Moments {
    std::vector<int> bones;           // the bones influencing the component
    std::vector<double> s;            // per listed bone
    std::vector<Eigen::Vector3d> m;   // per listed bone, of the points
    std::vector<Eigen::Vector3d> dm;  // per displacement, per listed bone
    std::vector<Term> terms;
  };
  std::vector<Moments> moments_;
  int displacements_ = 0;
};

}  // namespace skinning
