#include "skinning/geometry/poisson_stitching.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "skinning/error.h"
#include "skinning/geometry/laplacian.h"
#include "skinning/geometry/simd.h"
#include "skinning/parallel.h"

namespace skinning {
namespace {

// b(v) = sum over the corners (f, c) of v of T_f (A_f g_c), for the free rows
// [begin, end): a gather over each row's corners (listed in face order, so the
// sum is the same for any split into chunks), which lets the rows be assembled
// in parallel without two threads writing one row.
SKINNING_SIMD_CLONES
void assembleRightHandSide(Eigen::Index begin, Eigen::Index end, const int* rowStart, const int* corner,
                           const double* T, const double* G, double* BX, double* BY, double* BZ) {
  for (Eigen::Index row = begin; row < end; ++row) {
    double bx = 0, by = 0, bz = 0;
    for (int j = rowStart[row]; j < rowStart[row + 1]; ++j) {
      const int fc = corner[j];                                       // 3 f + c
      const double* t = T + 9 * static_cast<std::ptrdiff_t>(fc / 3);  // column-major 3 x 3
      const double* g = G + 3 * static_cast<std::ptrdiff_t>(fc);
      const double gx = g[0], gy = g[1], gz = g[2];
      bx += t[0] * gx + t[3] * gy + t[6] * gz;
      by += t[1] * gx + t[4] * gy + t[7] * gz;
      bz += t[2] * gx + t[5] * gy + t[8] * gz;
    }
    BX[row] = bx;
    BY[row] = by;
    BZ[row] = bz;
  }
}

}  // namespace

void PoissonStitching::bind(const Mesh& rest, const std::vector<int>& fixed) {
  const Eigen::Index n = rest.vertexCount();
  const Eigen::Index m = rest.faceCount();
  if (rest.V.cols() != 3 || (m > 0 && rest.F.cols() != 3))
    throw Error("Poisson stitching: V and F must have 3 columns");
  if (m > 0 && (rest.F.minCoeff() < 0 || rest.F.maxCoeff() >= n))
    throw Error("Poisson stitching: a face index is outside [0, " + std::to_string(n) + ")");
  F_ = rest.F;
  fixed_ = fixed;

  // Gradients, areas and the faces that count.
  const std::vector<bool> degenerate = degenerateTriangles(rest.V, rest.F);
  scaledGradients_.assign(9 * static_cast<std::size_t>(m), 0.0);
  normals_.assign(3 * static_cast<std::size_t>(m), 0.0);
  areas_ = Eigen::VectorXd::Zero(m);
  degenerate_ = static_cast<int>(std::count(degenerate.begin(), degenerate.end(), true));
  // The faces that count: the rest mesh itself unless some are degenerate (no copy of V or F then).
  Mesh withoutDegenerate;
  if (degenerate_ > 0) {
    withoutDegenerate.V = rest.V;
    withoutDegenerate.F.resize(m - degenerate_, 3);
    for (Eigen::Index f = 0, kept = 0; f < m; ++f)
      if (!degenerate[f]) withoutDegenerate.F.row(kept++) = rest.F.row(f);
  }
  const Mesh& counted = degenerate_ > 0 ? withoutDegenerate : rest;
  for (Eigen::Index f = 0; f < m; ++f) {
    if (degenerate[f]) continue;
    const Eigen::Vector3d p[3] = {rest.V.row(rest.F(f, 0)), rest.V.row(rest.F(f, 1)), rest.V.row(rest.F(f, 2))};
    const Eigen::Vector3d cross = (p[1] - p[0]).cross(p[2] - p[0]);
    const double doubleArea = cross.norm();
    const Eigen::Vector3d normal = cross / doubleArea;
    areas_(f) = 0.5 * doubleArea;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d edge = p[(i + 2) % 3] - p[(i + 1) % 3];  // opposite vertex i, counter-clockwise
      // A_f g_i = A_f (n x e_i) / (2 A_f) = (n x e_i) / 2
      Eigen::Map<Eigen::Vector3d>(scaledGradients_.data() + 9 * f + 3 * i) = 0.5 * normal.cross(edge);
    }
    Eigen::Map<Eigen::Vector3d>(normals_.data() + 3 * f) = normal;
  }

  // Vertex roles: fixed, free, or the anchor of a loose component.
  Eigen::VectorXi fixedIndex = Eigen::VectorXi::Constant(n, -1);
  for (std::size_t r = 0; r < fixed.size(); ++r) {
    const int v = fixed[r];
    if (v < 0 || v >= n) throw Error("Poisson stitching: fixed vertex " + std::to_string(v) + " is outside the mesh");
    if (fixedIndex(v) >= 0) throw Error("Poisson stitching: vertex " + std::to_string(v) + " is fixed twice");
    fixedIndex(v) = static_cast<int>(r);
  }
  const Components components = connectedComponents(counted);
  std::vector<char> held(static_cast<std::size_t>(components.count), 0);
  for (int v : fixed) held[components.label(v)] = 1;
  Eigen::VectorXd vertexArea = Eigen::VectorXd::Zero(n);
  for (Eigen::Index f = 0; f < m; ++f)
    for (int c = 0; c < 3; ++c) vertexArea(rest.F(f, c)) += areas_(f) / 3.0;
  loose_.clear();
  std::vector<int> looseOf(static_cast<std::size_t>(components.count), -1);
  for (Eigen::Index v = 0; v < n; ++v) {
    const int label = components.label(v);
    if (held[label]) continue;
    if (looseOf[label] < 0) {
      looseOf[label] = static_cast<int>(loose_.size());
      loose_.emplace_back();
      loose_.back().anchor = static_cast<int>(v);
    }
    loose_[looseOf[label]].vertices.push_back(static_cast<int>(v));
  }
  for (auto& component : loose_) {
    double area = 0;
    for (int v : component.vertices) area += vertexArea(v);
    component.weights.resize(component.vertices.size());
    for (std::size_t i = 0; i < component.vertices.size(); ++i)
      component.weights[i] = area > 0 ? vertexArea(component.vertices[i]) / area : 1.0 / component.vertices.size();
    fixedIndex(component.anchor) = static_cast<int>(fixed.size() + (&component - loose_.data()));
  }

  Eigen::VectorXi freeIndex = Eigen::VectorXi::Constant(n, -1);
  freeVertices_.clear();
  for (Eigen::Index v = 0; v < n; ++v)
    if (fixedIndex(v) < 0) {
      freeIndex(v) = static_cast<int>(freeVertices_.size());
      freeVertices_.push_back(static_cast<int>(v));
    }
  vertexIndex_.resize(n);
  for (Eigen::Index v = 0; v < n; ++v) vertexIndex_(v) = freeIndex(v) >= 0 ? freeIndex(v) : -1 - fixedIndex(v);

  // The corners of each free row, in face order (the right-hand side's gather).
  rowStart_.assign(freeVertices_.size() + 1, 0);
  for (Eigen::Index f = 0; f < m; ++f)
    for (int c = 0; c < 3; ++c)
      if (areas_(f) > 0 && vertexIndex_(rest.F(f, c)) >= 0) ++rowStart_[vertexIndex_(rest.F(f, c)) + 1];
  for (std::size_t r = 0; r < freeVertices_.size(); ++r) rowStart_[r + 1] += rowStart_[r];
  corners_.resize(static_cast<std::size_t>(rowStart_.back()));
  {
    std::vector<int> next(rowStart_.begin(), rowStart_.end() - 1);
    for (Eigen::Index f = 0; f < m; ++f)
      for (int c = 0; c < 3; ++c)
        if (areas_(f) > 0 && vertexIndex_(rest.F(f, c)) >= 0)
          corners_[next[vertexIndex_(rest.F(f, c))]++] = static_cast<int>(3 * f + c);
  }

  LaplacianBlocks blocks = cotangentLaplacianBlocks(rest.V, counted.F, freeIndex, fixedIndex);
  Aff_ = std::move(blocks.Aff);
  Afc_ = std::move(blocks.Afc);
  // A held vertex with no free neighbour leaves Afc_ narrower than the held block.
  Afc_.conservativeResize(Aff_.rows(), static_cast<Eigen::Index>(fixed.size() + loose_.size()));
  const auto start = std::chrono::steady_clock::now();
  cholesky_.factor(Aff_, "Poisson stitching");
  factorMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  B_.resize(Aff_.rows(), 3);
  held_.resize(Afc_.cols(), 3);
}

void PoissonStitching::solve(const std::vector<Eigen::Matrix3d>& targets, const Eigen::MatrixXd& fixedPositions,
                             const Eigen::MatrixXd& looseCentroids, Eigen::MatrixXd& X) {
  const Eigen::Index n = vertexIndex_.size();
  if (static_cast<Eigen::Index>(targets.size()) != F_.rows())
    throw Error("Poisson stitching: " + std::to_string(targets.size()) + " targets for " + std::to_string(F_.rows()) +
                " faces");
  if (fixedPositions.rows() != static_cast<Eigen::Index>(fixed_.size()) || fixedPositions.cols() != 3)
    throw Error("Poisson stitching: expected " + std::to_string(fixed_.size()) + " x 3 fixed positions");
  if (looseCentroids.rows() != static_cast<Eigen::Index>(loose_.size()) || looseCentroids.cols() != 3)
    throw Error("Poisson stitching: expected " + std::to_string(loose_.size()) + " x 3 centroid targets");

  parallelFor(B_.rows(), kVertexGrain, [&](std::int64_t b, std::int64_t e) {
    assembleRightHandSide(b, e, rowStart_.data(), corners_.data(), targets.front().data(), scaledGradients_.data(),
                          B_.col(0).data(), B_.col(1).data(), B_.col(2).data());
  });
  held_.topRows(fixed_.size()) = fixedPositions;
  held_.bottomRows(loose_.size()).setZero();
  B_.noalias() -= Afc_ * held_;
  cholesky_.solveInPlace(B_);

  X.resize(n, 3);
  parallelFor(static_cast<std::int64_t>(freeVertices_.size()), kVertexGrain, [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t r = b; r < e; ++r) X.row(freeVertices_[r]) = B_.row(r);
  });
  for (std::size_t r = 0; r < fixed_.size(); ++r) X.row(fixed_[r]) = fixedPositions.row(r);
  for (std::size_t c = 0; c < loose_.size(); ++c) {
    X.row(loose_[c].anchor).setZero();
    const Eigen::RowVector3d shift = looseCentroids.row(c) - centroid(static_cast<int>(c), X).transpose();
    for (int v : loose_[c].vertices) X.row(v) += shift;
  }
}

Eigen::Vector3d PoissonStitching::centroid(int c, const Eigen::MatrixXd& X) const {
  const LooseComponent& component = loose_.at(static_cast<std::size_t>(c));
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < component.vertices.size(); ++i)
    sum += component.weights[i] * X.row(component.vertices[i]).transpose();
  return sum;
}

double PoissonStitching::relativeResidual(const std::vector<Eigen::Matrix3d>& targets, const Eigen::MatrixXd& X) const {
  if (static_cast<Eigen::Index>(targets.size()) != F_.rows() || X.rows() != vertexIndex_.size())
    throw Error("Poisson stitching residual: sizes do not match the bound mesh");
  double error = 0, norm = 0;
  for (Eigen::Index f = 0; f < F_.rows(); ++f) {
    if (areas_(f) == 0) continue;
    Eigen::Matrix3d J = Eigen::Matrix3d::Zero();  // X^T G_f
    for (int i = 0; i < 3; ++i)
      J += X.row(F_(f, i)).transpose() *
           Eigen::Map<const Eigen::Vector3d>(scaledGradients_.data() + 9 * f + 3 * i).transpose() / areas_(f);
    const Eigen::Vector3d normal = Eigen::Map<const Eigen::Vector3d>(normals_.data() + 3 * f);
    const Eigen::Matrix3d TP = targets[f] - (targets[f] * normal) * normal.transpose();
    error += areas_(f) * (J - TP).squaredNorm();
    norm += areas_(f) * TP.squaredNorm();
  }
  return norm > 0 ? std::sqrt(error / norm) : std::sqrt(error);
}

void faceDeformationGradients(const Mesh& rest, const Eigen::MatrixXd& U, std::vector<Eigen::Matrix3d>& out) {
  if (U.rows() != rest.vertexCount() || U.cols() != 3)
    throw Error("deformation gradients: the deformed shape must be #V x 3 like the rest shape");
  out.resize(static_cast<std::size_t>(rest.faceCount()));
  auto frame = [](const Eigen::MatrixXd& P, const Eigen::Vector3i& f, Eigen::Matrix3d& E) {
    const Eigen::Vector3d p0 = P.row(f[0]);
    E.col(0) = P.row(f[1]).transpose() - p0;
    E.col(1) = P.row(f[2]).transpose() - p0;
    const Eigen::Vector3d c = E.col(0).cross(E.col(1));
    const double len = c.norm();
    E.col(2) = len > 0 ? Eigen::Vector3d(c / std::sqrt(len)) : Eigen::Vector3d::Zero();
    return len;
  };
  for (Eigen::Index f = 0; f < rest.faceCount(); ++f) {
    const Eigen::Vector3i face = rest.F.row(f).transpose();
    Eigen::Matrix3d E0, E1;
    frame(rest.V, face, E0);
    frame(U, face, E1);
    Eigen::FullPivLU<Eigen::Matrix3d> lu(E0);
    out[f] = lu.isInvertible() ? Eigen::Matrix3d(E1 * lu.inverse()) : Eigen::Matrix3d::Identity();
  }
}

std::vector<int> rootHandleVertices(const Skeleton& skeleton, const Eigen::VectorXi& handles, Eigen::Index vertexCount,
                                    const std::string& who, std::vector<int>* rootOf) {
  const int K = skeleton.boneCount();
  if (handles.size() != vertexCount)
    throw Error(who + ": handles have " + std::to_string(handles.size()) + " entries for " +
                std::to_string(vertexCount) + " vertices");
  if (handles.size() > 0 && (handles.minCoeff() < -1 || handles.maxCoeff() >= K))
    throw Error(who + ": a handle names a bone outside -1.." + std::to_string(K - 1));
  std::vector<char> isRoot(static_cast<std::size_t>(K), 0);
  for (int r : skeleton.roots()) isRoot[r] = 1;
  std::vector<int> vertices;
  if (rootOf) rootOf->clear();
  std::vector<int> count(static_cast<std::size_t>(K), 0);
  for (Eigen::Index v = 0; v < vertexCount; ++v) {
    const int b = handles(v);
    if (b >= 0 && isRoot[b]) {
      vertices.push_back(static_cast<int>(v));
      if (rootOf) rootOf->push_back(b);
      ++count[b];
    }
  }
  for (int r : skeleton.roots())
    if (count[r] == 0)
      warn(who + ": root bone " + std::to_string(r) +
           " has no handle vertices, so it fixes nothing in the Poisson solve (mesh components without a fixed "
           "vertex are pinned by their centroid)");
  return vertices;
}

void LbsCentroids::bind(const std::vector<PoissonStitching::LooseComponent>& components, const SparseWeights& W,
                        const Eigen::MatrixXd& points) {
  if (points.rows() != W.vertexCount() || points.cols() != 3)
    throw Error("LBS centroids: points must be #V x 3 for the weights' #V");
  moments_.assign(components.size(), {});
  displacements_ = 0;
  std::vector<int> slot(static_cast<std::size_t>(W.boneCount()), -1);
  for (std::size_t c = 0; c < components.size(); ++c) {
    Moments& M = moments_[c];
    const auto& component = components[c];
    for (std::size_t i = 0; i < component.vertices.size(); ++i) {
      const int v = component.vertices[i];
      for (int j = W.begin(v); j < W.end(v); ++j) {
        const int k = W.bone(j);
        if (slot[k] < 0) {
          slot[k] = static_cast<int>(M.bones.size());
          M.bones.push_back(k);
          M.s.push_back(0.0);
          M.m.push_back(Eigen::Vector3d::Zero());
        }
        const double aw = component.weights[i] * W.weight(j);
        M.terms.push_back({v, slot[k], aw});
        M.s[slot[k]] += aw;
        M.m[slot[k]] += aw * points.row(v).transpose();
      }
    }
    for (int k : M.bones) slot[k] = -1;
  }
}

void LbsCentroids::addDisplacement(const Eigen::MatrixXd& D) {
  for (Moments& M : moments_) {
    const std::size_t base = M.dm.size();
    M.dm.resize(base + M.bones.size(), Eigen::Vector3d::Zero());
    for (const Term& t : M.terms) {
      if (t.vertex >= D.rows() || D.cols() != 3) throw Error("LBS centroids: displacement field must be #V x 3");
      M.dm[base + t.slot] += t.weight * D.row(t.vertex).transpose();
    }
  }
  ++displacements_;
}

void LbsCentroids::evaluate(const std::vector<RigidTransform>& bones, const double* coefficients,
                            Eigen::MatrixXd& out) const {
  out.resize(static_cast<Eigen::Index>(moments_.size()), 3);
  for (std::size_t c = 0; c < moments_.size(); ++c) {
    const Moments& M = moments_[c];
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t b = 0; b < M.bones.size(); ++b) {
      const RigidTransform& T = bones.at(static_cast<std::size_t>(M.bones[b]));
      Eigen::Vector3d m = M.m[b];
      for (int j = 0; j < displacements_; ++j) m += coefficients[j] * M.dm[j * M.bones.size() + b];
      sum += T.rotation * m + M.s[b] * T.translation;
    }
    out.row(c) = sum.transpose();
  }
}

}  // namespace skinning
