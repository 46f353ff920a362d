#include "skinning/geometry/polyharmonic.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

#include "skinning/error.h"
#include "skinning/geometry/laplacian.h"

namespace skinning {

Eigen::VectorXd lumpedVertexAreas(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Eigen::VectorXd areas = Eigen::VectorXd::Zero(V.rows());
  const std::vector<bool> degenerate = degenerateTriangles(V, F);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (degenerate[static_cast<std::size_t>(f)]) continue;
    const Eigen::RowVector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const double third = (b - a).cross(c - a).norm() / 6.0;
    for (int j = 0; j < 3; ++j) areas(F(f, j)) += third;
  }
  return areas;
}

Eigen::SparseMatrix<double> polyharmonicMatrix(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int order,
                                               int* degenerateFaces) {
  if (order < 1 || order > 3) throw Error("polyharmonic matrix: order " + std::to_string(order) + " is not 1, 2 or 3");
  const Eigen::SparseMatrix<double> L = cotangentLaplacian(V, F, degenerateFaces);
  if (order == 1) return -L;
  return polyharmonicMatrix(L, lumpedVertexAreas(V, F), order);
}

Eigen::SparseMatrix<double> polyharmonicMatrix(const Eigen::SparseMatrix<double>& L, Eigen::VectorXd mass, int order) {
  if (order < 1 || order > 3) throw Error("polyharmonic matrix: order " + std::to_string(order) + " is not 1, 2 or 3");
  if (L.rows() != L.cols() || L.rows() != mass.size()) throw Error("polyharmonic matrix: L and mass sizes differ");
  if (order == 1) return -L;
  const double positive = (mass.array() > 0).count();
  const double mean = positive > 0 ? mass.cwiseMax(0.0).sum() / positive : 1.0;
  for (Eigen::Index i = 0; i < mass.size(); ++i)
    if (!(mass(i) > 0)) mass(i) = mean;
  const Eigen::VectorXd inverse = mass.cwiseInverse();
  // M^-1 L: rows of L scaled (L is symmetric, so scale its columns' entries by row).
  Eigen::SparseMatrix<double> MinvL = inverse.asDiagonal() * L;
  Eigen::SparseMatrix<double> Q = L * MinvL;  // L M^-1 L
  if (order == 3) Q = -(Q * MinvL).eval();    // -L M^-1 L M^-1 L
  // Exact symmetry (the products are symmetric up to rounding).
  Eigen::SparseMatrix<double> Qt = Q.transpose();
  return 0.5 * (Q + Qt);
}

void splitBlocks(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXi& freeIndex,
                 const Eigen::VectorXi& fixedIndex, Eigen::SparseMatrix<double>& Aff,
                 Eigen::SparseMatrix<double>& Afc) {
  if (A.rows() != freeIndex.size() || A.cols() != freeIndex.size() || fixedIndex.size() != freeIndex.size())
    throw Error("splitBlocks: matrix and index sizes differ");
  const int nFree = freeIndex.size() ? freeIndex.maxCoeff() + 1 : 0;
  const int nFixed = fixedIndex.size() ? fixedIndex.maxCoeff() + 1 : 0;
  std::vector<Eigen::Triplet<double>> ff, fc;
  ff.reserve(static_cast<std::size_t>(A.nonZeros()));
  for (Eigen::Index c = 0; c < A.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it) {
      const int row = freeIndex(it.row());
      if (row < 0) continue;
      if (freeIndex(it.col()) >= 0)
        ff.emplace_back(row, freeIndex(it.col()), it.value());
      else if (fixedIndex(it.col()) >= 0)
        fc.emplace_back(row, fixedIndex(it.col()), it.value());
    }
  Aff.resize(nFree, nFree);
  Aff.setFromTriplets(ff.begin(), ff.end());
  Afc.resize(nFree, std::max(nFixed, 0));
  Afc.setFromTriplets(fc.begin(), fc.end());
}

}  // namespace skinning
