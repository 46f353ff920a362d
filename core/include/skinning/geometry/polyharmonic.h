#pragma once
// The k-harmonic energies of functions on a triangle mesh (Jacobson et al.
// 2010, "Mixed finite elements for variational surface modeling"; 2011,
// "Bounded biharmonic weights"), with L the cotangent Laplacian of laplacian.h
// (negative semi-definite) and M the lumped mass matrix:
//
//   k = 1   Q = -L                      integral of |grad w|^2
//   k = 2   Q = L M^-1 L                integral of (Laplacian w)^2
//   k = 3   Q = -L M^-1 L M^-1 L        integral of |grad Laplacian w|^2
//
// Q is symmetric positive semi-definite with Q 1 = 0, so the minimizers with
// Dirichlet values on some vertices of every component are unique, and
// constants are reproduced: weights solved per bone sum to 1.
// Boundary conditions on open meshes are the natural ones of the discrete
// operators (as in libigl's biharmonic and BBW weights).
#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace skinning {

// Lumped (barycentric) mass: a third of the area of each incident triangle,
// #V. Degenerate triangles add nothing; a vertex in no triangle gets 0.
Eigen::VectorXd lumpedVertexAreas(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

// Q of the file comment for order 1, 2 or 3 (Error otherwise); #V x #V. A
// vertex with no area takes the mean area in M^-1, so isolated vertices do not
// divide by zero. degenerateFaces as for cotangentLaplacian.
Eigen::SparseMatrix<double> polyharmonicMatrix(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int order,
                                               int* degenerateFaces = nullptr);

// The same Q from any Laplacian L (#n x #n, symmetric, negative semi-definite,
// L 1 = 0: a surface's, a tetrahedral mesh's of tet_laplacian.h, or a sum of
// such on disjoint vertex sets) and its lumped mass (#n; entries that are not
// positive take the mean of the positive ones). Error for another order.
Eigen::SparseMatrix<double> polyharmonicMatrix(const Eigen::SparseMatrix<double>& L, Eigen::VectorXd mass, int order);

// The blocks A_ff (#free x #free) and A_fc (#free x #fixed) of a #V x #V matrix,
// for freeIndex / fixedIndex as in LaplacianBlocks (entries of vertices that are
// neither are dropped).
void splitBlocks(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXi& freeIndex,
                 const Eigen::VectorXi& fixedIndex, Eigen::SparseMatrix<double>& Aff, Eigen::SparseMatrix<double>& Afc);

}  // namespace skinning
