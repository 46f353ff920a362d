#include "skinning/geometry/laplacian.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "skinning/error.h"
#include "skinning/parallel.h"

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

}  // namespace

LaplacianBlocks cotangentLaplacianBlocks(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                         const Eigen::VectorXi& freeIndex, const Eigen::VectorXi& fixedIndex) {
  checkFaces(V, F);
  const Eigen::Index n = V.rows();
  if (freeIndex.size() != n || fixedIndex.size() != n)
    throw Error("cotangent Laplacian blocks: freeIndex and fixedIndex need one entry per vertex (" + std::to_string(n) +
                ")");
  int freeCount = 0, fixedCount = 0;
  for (Eigen::Index v = 0; v < n; ++v) {
    if (freeIndex(v) < -1 || fixedIndex(v) < -1)
      throw Error("cotangent Laplacian blocks: negative index other than -1 at vertex " + std::to_string(v));
    if (freeIndex(v) >= 0 && fixedIndex(v) >= 0)
      throw Error("cotangent Laplacian blocks: vertex " + std::to_string(v) + " is both free and fixed");
    freeCount = std::max(freeCount, freeIndex(v) + 1);
    fixedCount = std::max(fixedCount, fixedIndex(v) + 1);
  }
  std::vector<char> seenFree(static_cast<std::size_t>(freeCount), 0),
      seenFixed(static_cast<std::size_t>(fixedCount), 0);
  for (Eigen::Index v = 0; v < n; ++v) {
    if (freeIndex(v) >= 0 && std::exchange(seenFree[freeIndex(v)], 1))
      throw Error("cotangent Laplacian blocks: free index " + std::to_string(freeIndex(v)) + " is used twice");
    if (fixedIndex(v) >= 0 && std::exchange(seenFixed[fixedIndex(v)], 1))
      throw Error("cotangent Laplacian blocks: fixed index " + std::to_string(fixedIndex(v)) + " is used twice");
  }

  // Half the cotangent of the angle at each corner, the weight of the edge
  // opposite it (edge c joins corners c + 1 and c + 2); degenerate faces skipped.
  const Eigen::Index m = F.rows();
  std::vector<double> weight(3 * static_cast<std::size_t>(m), 0.0);
  std::vector<char> skipped(static_cast<std::size_t>(m), 0);
  parallelFor(m, 16384, [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t f = b; f < e; ++f) {
      const Eigen::Vector3d p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
      const Eigen::Vector3d e0 = p2 - p1, e1 = p0 - p2, e2 = p1 - p0;  // edge i opposite vertex i
      const double doubleArea = nondegenerateDoubleArea(e0, e1, e2);
      if (doubleArea == 0.0) {
        skipped[f] = 1;
        continue;
      }
      // cot(angle at vertex i) = (dot of the two edges leaving it) / (2 area).
      const double half = 0.5 / doubleArea;
      weight[3 * f + 0] = -e1.dot(e2) * half;
      weight[3 * f + 1] = -e2.dot(e0) * half;
      weight[3 * f + 2] = -e0.dot(e1) * half;
    }
  });
  LaplacianBlocks blocks;
  blocks.degenerateFaces = static_cast<int>(std::count(skipped.begin(), skipped.end(), 1));

  // The corners of each free vertex, in face order.
  std::vector<int> rowVertex(static_cast<std::size_t>(freeCount), -1);
  for (Eigen::Index v = 0; v < n; ++v)
    if (freeIndex(v) >= 0) rowVertex[freeIndex(v)] = static_cast<int>(v);
  std::vector<int> rowStart(static_cast<std::size_t>(freeCount) + 1, 0);
  for (Eigen::Index f = 0; f < m; ++f)
    for (int c = 0; c < 3; ++c)
      if (freeIndex(F(f, c)) >= 0) ++rowStart[freeIndex(F(f, c)) + 1];
  for (int r = 0; r < freeCount; ++r) rowStart[r + 1] += rowStart[r];
  std::vector<int> corners(static_cast<std::size_t>(rowStart.back()));
  {
    std::vector<int> next(rowStart.begin(), rowStart.end() - 1);
    for (Eigen::Index f = 0; f < m; ++f)
      for (int c = 0; c < 3; ++c)
        if (const int r = freeIndex(F(f, c)); r >= 0) corners[next[r]++] = static_cast<int>(3 * f + c);
  }

  // Each free row gathers its edges from its corners: the entries, and the
  // diagonal, sum in face order (and within a face in edge order), so the rows
  // can be built in parallel and A_ff comes out exactly symmetric.
  struct Rows {
    std::vector<int> ffLength, ffIndex, fcLength, fcIndex;
    std::vector<double> ffValue, fcValue;
  };
  auto add = [](std::vector<int>& index, std::vector<double>& value, std::size_t begin, int column, double v) {
    for (std::size_t s = begin; s < index.size(); ++s)
      if (index[s] == column) {
        value[s] += v;
        return;
      }
    index.push_back(column);
    value.push_back(v);
  };
  auto sortRow = [](std::vector<int>& index, std::vector<double>& value, std::size_t begin) {
    for (std::size_t a = begin + 1; a < index.size(); ++a)
      for (std::size_t b = a; b > begin && index[b - 1] > index[b]; --b) {
        std::swap(index[b - 1], index[b]);
        std::swap(value[b - 1], value[b]);
      }
  };
  constexpr std::int64_t grain = 16384;
  std::vector<Rows> chunks(static_cast<std::size_t>(chunkCount(freeCount, grain)));
  parallelChunks(freeCount, grain, [&](std::int64_t chunk, std::int64_t begin, std::int64_t end) {
    Rows& out = chunks[static_cast<std::size_t>(chunk)];
    // At most two neighbours per corner and the diagonal per row: sized once, never regrown.
    const std::size_t rows = static_cast<std::size_t>(end - begin);
    const std::size_t bound = 2 * static_cast<std::size_t>(rowStart[end] - rowStart[begin]) + rows;
    out.ffLength.reserve(rows), out.fcLength.reserve(rows);
    out.ffIndex.reserve(bound), out.ffValue.reserve(bound), out.fcIndex.reserve(bound), out.fcValue.reserve(bound);
    for (std::int64_t r = begin; r < end; ++r) {
      const int v = rowVertex[r];
      const std::size_t ffBegin = out.ffIndex.size(), fcBegin = out.fcIndex.size();
      double diagonal = 0;
      for (int k = rowStart[r]; k < rowStart[r + 1]; ++k) {
        const int f = corners[k] / 3, c = corners[k] % 3;
        if (skipped[f]) continue;
        for (int e = 0; e < 3; ++e) {
          if (e == c) continue;  // the edge opposite v
          const int a = F(f, (e + 1) % 3), b = F(f, (e + 2) % 3);
          const int u = a == v ? b : a;
          const double w = weight[3 * static_cast<std::size_t>(f) + e];
          if (const int fu = freeIndex(u); fu >= 0) {
            add(out.ffIndex, out.ffValue, ffBegin, fu, -w);
            diagonal += w;
          } else if (const int cu = fixedIndex(u); cu >= 0) {
            add(out.fcIndex, out.fcValue, fcBegin, cu, -w);
            diagonal += w;
          }
        }
      }
      out.ffIndex.push_back(static_cast<int>(r));
      out.ffValue.push_back(diagonal);
      sortRow(out.ffIndex, out.ffValue, ffBegin);
      sortRow(out.fcIndex, out.fcValue, fcBegin);
      out.ffLength.push_back(static_cast<int>(out.ffIndex.size() - ffBegin));
      out.fcLength.push_back(static_cast<int>(out.fcIndex.size() - fcBegin));
    }
  });

  // Compressed storage straight from the rows: A_ff is symmetric, so its rows
  // are its (column-major) columns; A_fc goes through a row-major matrix.
  auto fill = [&](auto& M, auto length, auto index, auto value) {
    std::size_t nonZeros = 0;
    for (const Rows& c : chunks) nonZeros += (c.*index).size();
    M.resizeNonZeros(static_cast<Eigen::Index>(nonZeros));
    auto* outer = M.outerIndexPtr();
    outer[0] = 0;
    std::size_t row = 0, at = 0;
    for (const Rows& c : chunks) {
      for (int len : c.*length) {
        outer[row + 1] = outer[row] + len;
        ++row;
      }
      std::copy((c.*index).begin(), (c.*index).end(), M.innerIndexPtr() + at);
      std::copy((c.*value).begin(), (c.*value).end(), M.valuePtr() + at);
      at += (c.*index).size();
    }
  };
  blocks.Aff = Eigen::SparseMatrix<double>(freeCount, freeCount);
  fill(blocks.Aff, &Rows::ffLength, &Rows::ffIndex, &Rows::ffValue);
  Eigen::SparseMatrix<double, Eigen::RowMajor> fc(freeCount, fixedCount);
  fill(fc, &Rows::fcLength, &Rows::fcIndex, &Rows::fcValue);
  blocks.Afc = fc;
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
