#include "skinning/geometry/smoothing.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "skinning/error.h"
#include "skinning/geometry/laplacian.h"
#include "skinning/parallel.h"

namespace skinning {

SmoothingWeights smoothingWeightsFromName(const std::string& name, const std::string& who) {
  if (name == "uniform") return SmoothingWeights::Uniform;
  if (name == "cotangent") return SmoothingWeights::Cotangent;
  throw Error(who + ": unknown smoothing weights '" + name + "' (expected uniform or cotangent)");
}

const char* toString(SmoothingWeights weights) {
  return weights == SmoothingWeights::Uniform ? "uniform" : "cotangent";
}

Eigen::SparseMatrix<double> SmoothingGraph::laplacian() const {
  const Eigen::Index n = vertexCount();
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(neighbour.size() + static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int e = start[i]; e < start[i + 1]; ++e)
      if (weight[e] != 0.0) entries.emplace_back(static_cast<int>(i), neighbour[e], -weight[e]);
    entries.emplace_back(static_cast<int>(i), static_cast<int>(i), degree(i));
  }
  Eigen::SparseMatrix<double> K(n, n);
  K.setFromTriplets(entries.begin(), entries.end());
  return K;
}

SmoothingGraph smoothingGraph(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, SmoothingWeights weights,
                              const std::string& who) {
  if (V.cols() != 3) throw Error(who + ": rest positions must be #V x 3, got " + std::to_string(V.cols()) + " columns");
  if (F.rows() > 0 && F.cols() != 3)
    throw Error(who + ": faces must be #F x 3 triangles, got " + std::to_string(F.cols()) + " columns");
  if (!V.allFinite()) throw Error(who + ": the rest positions contain a non-finite value");
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()))
    throw Error(who + ": a face index is outside [0, " + std::to_string(V.rows()) + ")");

  const Eigen::Index n = V.rows();
  const std::vector<std::vector<int>> adjacency = vertexAdjacency(F, n);
  SmoothingGraph g;
  Eigen::SparseMatrix<double> L;
  if (weights == SmoothingWeights::Cotangent) L = cotangentLaplacian(V, F, &g.degenerateFaces);

  g.start.assign(static_cast<std::size_t>(n) + 1, 0);
  for (Eigen::Index i = 0; i < n; ++i)
    g.start[i + 1] = g.start[i] + static_cast<int>(adjacency[static_cast<std::size_t>(i)].size());
  g.neighbour.resize(static_cast<std::size_t>(g.start[n]));
  g.weight.resize(g.neighbour.size());
  g.degree = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    int e = g.start[i];
    for (int j : adjacency[static_cast<std::size_t>(i)]) {
      double c = 1.0;
      if (weights == SmoothingWeights::Cotangent) {
        c = L.coeff(static_cast<Eigen::Index>(j), i);  // column i holds row j: symmetric
        if (c < 0.0) {
          if (j > i) ++g.clampedEdges;  // each edge once
          c = 0.0;
        }
      }
      g.neighbour[e] = j;
      g.weight[e] = c;
      g.degree(i) += c;
      ++e;
    }
    if (!(g.degree(i) > 0.0)) ++g.isolatedVertices;
  }
  return g;
}

ExplicitSmoother::ExplicitSmoother(const SmoothingGraph& graph, double step, const std::string& who)
    : start_(graph.start), neighbour_(graph.neighbour), weight_(graph.weight) {
  if (!(step > 0.0 && step <= 1.0))
    throw Error(who + ": smoothing step must be in (0, 1], got " + std::to_string(step));
  const Eigen::Index n = graph.vertexCount();
  diagonal_.assign(static_cast<std::size_t>(n), 1.0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = graph.degree(i);
    if (!(d > 0.0)) {
      for (int e = start_[i]; e < start_[i + 1]; ++e) weight_[e] = 0.0;
      continue;
    }
    diagonal_[i] = 1.0 - step;
    for (int e = start_[i]; e < start_[i + 1]; ++e) weight_[e] *= step / d;
  }
}

void ExplicitSmoother::step(const Eigen::MatrixXd& X, Eigen::MatrixXd& out) const {
  const Eigen::Index n = vertexCount();
  out.resize(n, 3);
  const double* x = X.col(0).data();
  const double* y = X.col(1).data();
  const double* z = X.col(2).data();
  double* ox = out.col(0).data();
  double* oy = out.col(1).data();
  double* oz = out.col(2).data();
  const int* start = start_.data();
  const int* nb = neighbour_.data();
  const double* w = weight_.data();
  parallelFor(n, kVertexGrain, [&](std::int64_t begin, std::int64_t end) {
    for (Eigen::Index i = begin; i < end; ++i) {
      const double a = diagonal_[i];
      double sx = a * x[i], sy = a * y[i], sz = a * z[i];
      for (int e = start[i]; e < start[i + 1]; ++e) {
        const int j = nb[e];
        sx += w[e] * x[j];
        sy += w[e] * y[j];
        sz += w[e] * z[j];
      }
      ox[i] = sx;
      oy[i] = sy;
      oz[i] = sz;
    }
  });
}

void ExplicitSmoother::smooth(const Eigen::MatrixXd& X, int iterations, Eigen::MatrixXd& out,
                              Eigen::MatrixXd& scratch) const {
  if (iterations <= 0) {
    out = X;
    return;
  }
  // Ping-pong so that the last step lands in out.
  const Eigen::MatrixXd* source = &X;
  for (int k = 0; k < iterations; ++k) {
    Eigen::MatrixXd& target = ((iterations - 1 - k) % 2 == 0) ? out : scratch;
    step(*source, target);
    source = &target;
  }
}

ImplicitSmoother::ImplicitSmoother(const SmoothingGraph& graph, double step, const std::string& who) {
  if (!(step > 0.0) || !std::isfinite(step))
    throw Error(who + ": implicit smoothing step must be > 0, got " + std::to_string(step));
  mass_ = graph.degree;
  for (Eigen::Index i = 0; i < mass_.size(); ++i)
    if (!(mass_(i) > 0.0)) mass_(i) = 1.0;
  Eigen::SparseMatrix<double> A = step * graph.laplacian();
  for (Eigen::Index i = 0; i < mass_.size(); ++i) A.coeffRef(i, i) += mass_(i);
  solver_.factor(A, who + ": implicit smoothing matrix D + lambda K");
}

void ImplicitSmoother::smooth(Eigen::MatrixXd& X, int iterations) const {
  for (int k = 0; k < iterations; ++k) {
    X.array().colwise() *= mass_.array();
    solver_.solveInPlace(X);
  }
}

}  // namespace skinning
