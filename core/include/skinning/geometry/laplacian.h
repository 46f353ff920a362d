#pragma once
// The cotangent Laplacian of a triangle mesh (Pinkall & Polthier 1993; Meyer et
// al. 2003), with libigl's sign convention:
//
//   L_ij = (cot a_ij + cot b_ij) / 2   for an edge ij, a_ij and b_ij the angles
//                                      opposite to it (one of them on a boundary)
//   L_ii = -sum_j L_ij
//
// so L is symmetric and negative semi-definite (positive definite after
// negation and removal of one constrained vertex per connected component).
//
// Degenerate triangles (zero area up to rounding: twice the area below 1e-14
// times the sum of the squared edge lengths, or non-finite coordinates) would
// give infinite cotangents; they are skipped and counted.
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace skinning {

// V  #V x 3 vertex positions, F  #F x 3 triangles (indices into V).
// Returns L, #V x #V. degenerateFaces (optional) receives the number of
// skipped triangles. Throws Error for an index of F outside [0, #V).
Eigen::SparseMatrix<double> cotangentLaplacian(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                               int* degenerateFaces = nullptr);

// Vertex adjacency of a triangle mesh: the neighbours of each vertex along the
// edges of F, sorted and without repeats. F #F x 3 (indices in [0, vertexCount),
// else Error). Returns vertexCount lists; a vertex in no triangle has none.
std::vector<std::vector<int>> vertexAdjacency(const Eigen::MatrixXi& F, Eigen::Index vertexCount);

// The uniform (graph, "umbrella") Laplacian, with the cotangent one's sign
// convention: L_ij = 1 for every edge ij of F, L_ii = -(number of neighbours).
// #V x #V (vertexCount), symmetric, rows sum to 0. Throws Error as above.
Eigen::SparseMatrix<double> uniformLaplacian(const Eigen::MatrixXi& F, Eigen::Index vertexCount);

// The triangles the Laplacian skips: #F flags, true for a degenerate triangle.
// Useful to find the components the Laplacian actually connects.
std::vector<bool> degenerateTriangles(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

// The Laplace equation L x = 0 with Dirichlet values on some vertices, split
// into blocks of A = -L without slicing L:
//
//   A_ff x_f = -A_fc x_c
//
// assembled straight from the triangles.
struct LaplacianBlocks {
  Eigen::SparseMatrix<double> Aff;  // #free x #free, -L between free vertices (full, symmetric)
  Eigen::SparseMatrix<double> Afc;  // #free x #fixed, -L from free to fixed vertices
  int degenerateFaces = 0;          // triangles skipped, see above
};

// freeIndex  #V: row of vertex v in the free block, or -1 if v is not free
// fixedIndex #V: column of vertex v in the fixed block, or -1 if v is not fixed
// A vertex that is neither free nor fixed is left out: its edges are ignored
// (use it for vertices whose values are decided otherwise). The indices must
// be 0..#free-1 and 0..#fixed-1 (the block sizes are one more than the
// largest index). Throws Error for mismatched sizes, a vertex that is both,
// or an index of F outside [0, #V).
LaplacianBlocks cotangentLaplacianBlocks(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                         const Eigen::VectorXi& freeIndex, const Eigen::VectorXi& fixedIndex);

}  // namespace skinning
