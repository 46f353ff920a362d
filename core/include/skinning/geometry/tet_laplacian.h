#pragma once
// The cotangent Laplacian and lumped mass of a tetrahedral mesh, the volume
// counterparts of laplacian.h and polyharmonic.h's lumpedVertexAreas, with the
// same sign convention (L symmetric, negative semi-definite, L 1 = 0):
//
//   L_ij = sum over the tetrahedra with edge ij of  l_kl cot(theta_kl) / 6,
//          kl the tetrahedron's edge opposite to ij, l_kl its length and
//          theta_kl the dihedral angle at it
//   L_ii = -sum_j L_ij
//   M_ii = a quarter of the volume of every tetrahedron at vertex i (lumped)
//
// This is the linear finite element stiffness matrix (negated), so L x = 0 at
// every interior vertex when x is a linear function of the position.
// Degenerate tetrahedra (|6 volume| below 1e-12 times the cube of the longest
// edge, or non-finite coordinates) are skipped and counted.
#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace skinning {

// V #V x 3 vertex positions, T #T x 4 tetrahedra (indices into V, either
// orientation). Returns L, #V x #V. degenerateTets (optional) receives the
// number of skipped tetrahedra. Throws Error for an index of T outside [0, #V)
// or T without 4 columns.
Eigen::SparseMatrix<double> tetCotangentLaplacian(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T,
                                                  int* degenerateTets = nullptr);

// The lumped mass: #V, a quarter of the (unsigned) volume of each tetrahedron
// at the vertex; degenerate tetrahedra add nothing; a vertex in no tetrahedron
// gets 0. The entries sum to the volume of the mesh. Errors as above.
Eigen::VectorXd lumpedVertexVolumes(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T);

}  // namespace skinning
