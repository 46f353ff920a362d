#include "skinning/geometry/laplacian.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "skinning/error.h"

namespace skinning {
namespace {

void checkFaces(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  if (V.cols() != 3) throw Error("cotangent Laplacian: V must be #V x 3, got " + std::to_string(V.cols()) + " columns");
  if (F.rows() > 0 && F.cols() != 3)
    throw Error("cotangent Laplacian: F must be #F x 3, got " + std::to_string(F.cols()) + " columns");
  if (F.size() == 0) return;
  if (F.minCoeff() < 0 || F.maxCoeff() >= V.rows())
    throw Error("cotangent Laplacian: a face index is outside [0, " + std::to_string(V.rows()) + ")");
}

// Twice the area of the triangle with edge vectors e0, e1, e2 (e0 + e1 + e2 = 0),
// or 0 if it is degenerate.
double nondegenerateDoubleArea(const Eigen::Vector3d& e0, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2) {
  const double doubleArea = e1.cross(e2).norm();
  const double scale = e0.squaredNorm() + e1.squaredNorm() + e2.squaredNorm();
  return (doubleArea > 1e-14 * scale && std::isfinite(doubleArea)) ? doubleArea : 0.0;
}

// Calls edge(i, j, w) for the three edges of every non-degenerate triangle, w
// being half the cotangent of the angle opposite to edge ij. Returns the number
// of degenerate triangles skipped.
template <class EdgeFunction>
int forEachCotangentEdge(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, EdgeFunction&& edge) {
  int degenerate = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int i0 = F(f, 0), i1 = F(f, 1), i2 = F(f, 2);
    const Eigen::Vector3d p0 = V.row(i0), p1 = V.row(i1), p2 = V.row(i2);
    const Eigen::Vector3d e0 = p2 - p1, e1 = p0 - p2, e2 = p1 - p0;  // edge i opposite vertex i
    const double doubleArea = nondegenerateDoubleArea(e0, e1, e2);
    if (doubleArea == 0.0) {
      ++degenerate;
      continue;
    }
    // cot(angle at vertex i) = (dot of the two edges leaving it) / (2 area).
    const double half = 0.5 / doubleArea;
    edge(i1, i2, -e1.dot(e2) * half);
    edge(i2, i0, -e2.dot(e0) * half);
    edge(i0, i1, -e0.dot(e1) * half);
  }
  return degenerate;
}

}  // namespace

LaplacianBlocks cotangentLaplacianBlocks(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                         const Eigen::VectorXi& freeIndex, const Eigen::VectorXi& fixedIndex) {
  checkFaces(V, F);
  const Eigen::Index n = V.rows();
  if (freeIndex.size() != n || fixedIndex.size() != n)
    throw Error("cotangent Laplacian blocks: freeIndex and fixedIndex need one entry per vertex (" +
                std::to_string(n) + ")");
  int freeCount = 0, fixedCount = 0;
  for (Eigen::Index v = 0; v < n; ++v) {
    if (freeIndex(v) < -1 || fixedIndex(v) < -1)
      throw Error("cotangent Laplacian blocks: negative index other than -1 at vertex " + std::to_string(v));
    if (freeIndex(v) >= 0 && fixedIndex(v) >= 0)
      throw Error("cotangent Laplacian blocks: vertex " + std::to_string(v) + " is both free and fixed");
    freeCount = std::max(freeCount, freeIndex(v) + 1);
    fixedCount = std::max(fixedCount, fixedIndex(v) + 1);
  }
  std::vector<char> seenFree(static_cast<std::size_t>(freeCount), 0), seenFixed(static_cast<std::size_t>(fixedCount), 0);
  for (Eigen::Index v = 0; v < n; ++v) {
    if (freeIndex(v) >= 0 && std::exchange(seenFree[freeIndex(v)], 1))
      throw Error("cotangent Laplacian blocks: free index " + std::to_string(freeIndex(v)) + " is used twice");
    if (fixedIndex(v) >= 0 && std::exchange(seenFixed[fixedIndex(v)], 1))
      throw Error("cotangent Laplacian blocks: fixed index " + std::to_string(fixedIndex(v)) + " is used twice");
  }

  using Triplet = Eigen::Triplet<double>;
  std::vector<Triplet> ff, fc;
  ff.reserve(static_cast<std::size_t>(6 * F.rows() + freeCount));
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(freeCount);

  LaplacianBlocks blocks;
  blocks.degenerateFaces = forEachCotangentEdge(V, F, [&](int i, int j, double w) {
    const int fi = freeIndex(i), fj = freeIndex(j);
    if (fi >= 0 && fj >= 0) {
      ff.emplace_back(fi, fj, -w);
      ff.emplace_back(fj, fi, -w);
      diagonal(fi) += w;
      diagonal(fj) += w;
    } else if (fi >= 0) {
      if (const int cj = fixedIndex(j); cj >= 0) {
        fc.emplace_back(fi, cj, -w);
        diagonal(fi) += w;
      }
    } else if (fj >= 0) {
      if (const int ci = fixedIndex(i); ci >= 0) {
        fc.emplace_back(fj, ci, -w);
        diagonal(fj) += w;
      }
    }
  });
  for (int i = 0; i < freeCount; ++i) ff.emplace_back(i, i, diagonal(i));

  blocks.Aff.resize(freeCount, freeCount);
  blocks.Aff.setFromTriplets(ff.begin(), ff.end());
  blocks.Afc.resize(freeCount, fixedCount);
  blocks.Afc.setFromTriplets(fc.begin(), fc.end());
  return blocks;
}

std::vector<bool> degenerateTriangles(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  checkFaces(V, F);
  std::vector<bool> degenerate(static_cast<std::size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
    degenerate[f] = nondegenerateDoubleArea(p2 - p1, p0 - p2, p1 - p0) == 0.0;
  }
  return degenerate;
}

std::vector<std::vector<int>> vertexAdjacency(const Eigen::MatrixXi& F, Eigen::Index vertexCount) {
  if (F.size() > 0 && (F.cols() != 3 || F.minCoeff() < 0 || F.maxCoeff() >= vertexCount))
    throw Error("vertexAdjacency: F must be #F x 3 with indices in [0, " + std::to_string(vertexCount) + ")");
  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(vertexCount));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = F(f, k), j = F(f, (k + 1) % 3);
      if (i == j) continue;
      neighbours[static_cast<std::size_t>(i)].push_back(j);
      neighbours[static_cast<std::size_t>(j)].push_back(i);
    }
  for (auto& list : neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return neighbours;
}

Eigen::SparseMatrix<double> uniformLaplacian(const Eigen::MatrixXi& F, Eigen::Index vertexCount) {
  const std::vector<std::vector<int>> neighbours = vertexAdjacency(F, vertexCount);
  std::vector<Eigen::Triplet<double>> entries;
  for (Eigen::Index i = 0; i < vertexCount; ++i) {
    const auto& list = neighbours[static_cast<std::size_t>(i)];
    for (int j : list) entries.emplace_back(static_cast<int>(i), j, 1.0);
    entries.emplace_back(static_cast<int>(i), static_cast<int>(i), -static_cast<double>(list.size()));
  }
  Eigen::SparseMatrix<double> L(vertexCount, vertexCount);
  L.setFromTriplets(entries.begin(), entries.end());
  return L;
}

Eigen::SparseMatrix<double> cotangentLaplacian(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                               int* degenerateFaces) {
  const Eigen::Index n = V.rows();
  const Eigen::VectorXi all = Eigen::VectorXi::LinSpaced(n, 0, static_cast<int>(n) - 1);
  LaplacianBlocks blocks = cotangentLaplacianBlocks(V, F, all, Eigen::VectorXi::Constant(n, -1));
  if (degenerateFaces) *degenerateFaces = blocks.degenerateFaces;
  return -blocks.Aff;
}

}  // namespace skinning
