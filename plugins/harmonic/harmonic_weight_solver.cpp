#include "harmonic_weight_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "skinning/geometry/laplacian.h"
#include "skinning/geometry/sparse_cholesky.h"

namespace skinning::plugins {
namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void checkInput(const Eigen::MatrixXd& V, const Eigen::VectorXi& handles, int boneCount) {
  const Eigen::Index vertexCount = V.rows();
  if (boneCount <= 0) throw Error("harmonic weights: the skeleton has no bones");
  for (Eigen::Index v = 0; v < vertexCount; ++v)
    if (!V.row(v).allFinite())
      throw Error("harmonic weights: vertex " + std::to_string(v) + " has a non-finite coordinate");
  if (handles.size() != vertexCount)
    throw Error("harmonic weights: " + std::to_string(handles.size()) + " handle entries for a mesh of " +
                std::to_string(vertexCount) + " vertices (one bone index or -1 per vertex)");
  for (Eigen::Index v = 0; v < handles.size(); ++v)
    if (handles(v) < -1 || handles(v) >= boneCount)
      throw Error("harmonic weights: vertex " + std::to_string(v) + " is a handle of bone " +
                  std::to_string(handles(v)) + ", outside -1.." + std::to_string(boneCount - 1));
  if ((handles.array() < 0).all()) throw Error("harmonic weights: no handle vertices (select handles first)");
}

// Connected components over the triangles the Laplacian uses (degenerate ones
// connect nothing, so they must not join components here either).
Components laplacianComponents(const Mesh& mesh) {
  const std::vector<bool> degenerate = degenerateTriangles(mesh.V, mesh.F);
  const auto kept = static_cast<Eigen::Index>(std::count(degenerate.begin(), degenerate.end(), false));
  if (kept == mesh.faceCount()) return connectedComponents(mesh);
  Mesh nondegenerate;
  nondegenerate.V = mesh.V;
  nondegenerate.F.resize(kept, 3);
  for (Eigen::Index f = 0, row = 0; f < mesh.faceCount(); ++f)
    if (!degenerate[f]) nondegenerate.F.row(row++) = mesh.F.row(f);
  return connectedComponents(nondegenerate);
}

// The vertex with anchored[s] set that is nearest to any vertex of `component`.
// With c the component's centroid and r its radius around c, the distance from
// s to the component lies in [|s - c| - r, |s - c| + r]. Only the anchored
// vertices whose lower bound is below the smallest upper bound can be nearest;
// they are visited by increasing lower bound until it exceeds the best distance.
int nearestAnchoredVertex(const Eigen::MatrixXd& V, const std::vector<int>& component,
                          const std::vector<char>& anchored) {
  Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
  for (int v : component) centroid += V.row(v);
  centroid /= double(component.size());
  double radius = 0;
  for (int v : component) radius = std::max(radius, (V.row(v) - centroid).norm());

  const Eigen::VectorXd toCentroid = (V.rowwise() - centroid).rowwise().norm();
  double upper = std::numeric_limits<double>::infinity();
  for (Eigen::Index s = 0; s < V.rows(); ++s)
    if (anchored[s]) upper = std::min(upper, toCentroid(s) + radius);
  std::vector<std::pair<double, int>> candidates;  // (lower bound, anchored vertex)
  for (Eigen::Index s = 0; s < V.rows(); ++s)
    if (anchored[s] && toCentroid(s) - radius <= upper) candidates.emplace_back(toCentroid(s) - radius, int(s));
  std::sort(candidates.begin(), candidates.end());

  int best = -1;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (const auto& [bound, s] : candidates) {
    if (bound > 0 && bound * bound >= bestDistance) break;
    for (int v : component) {
      const double d = (V.row(s) - V.row(v)).squaredNorm();
      if (d < bestDistance) bestDistance = d, best = s;
    }
  }
  return best;
}

// sum_k W(v, k) for each row v, column by column (W is column-major).
Eigen::VectorXd rowSums(const Eigen::MatrixXd& W) {
  Eigen::VectorXd sums = Eigen::VectorXd::Zero(W.rows());
  for (Eigen::Index k = 0; k < W.cols(); ++k) sums += W.col(k);
  return sums;
}

double partitionOfUnityError(const Eigen::MatrixXd& W) {
  return W.rows() ? (rowSums(W).array() - 1.0).abs().maxCoeff() : 0.0;
}

// Clamps W to [0, 1] and renormalizes its rows; returns the largest violation.
double clampAndRenormalize(Eigen::MatrixXd& W) {
  if (W.size() == 0) return 0.0;
  const double violation = std::max({0.0, -W.minCoeff(), W.maxCoeff() - 1.0});
  // A row without a positive entry cannot occur for a partition of unity; should
  // one appear anyway, it goes entirely to its largest weight.
  std::vector<std::pair<Eigen::Index, Eigen::Index>> nonPositiveRows;
  if (violation > 0) {
    Eigen::VectorXd rowMax = W.col(0);
    for (Eigen::Index k = 1; k < W.cols(); ++k) rowMax = rowMax.cwiseMax(W.col(k));
    for (Eigen::Index v = 0; v < W.rows(); ++v)
      if (!(rowMax(v) > 0)) {
        Eigen::Index strongest;
        W.row(v).maxCoeff(&strongest);
        nonPositiveRows.emplace_back(v, strongest);
      }
  }
  W.array() = W.array().max(0.0).min(1.0);
  for (const auto& [v, strongest] : nonPositiveRows) W(v, strongest) = 1.0;
  const Eigen::ArrayXd inverseSums = rowSums(W).array().inverse();
  for (Eigen::Index k = 0; k < W.cols(); ++k) W.col(k).array() *= inverseSums;
  return violation;
}

// Keeps the `count` largest weights of each row, renormalized.
void keepLargestInfluences(Eigen::MatrixXd& W, int count) {
  if (count <= 0 || count >= W.cols()) return;
  std::vector<int> order(static_cast<std::size_t>(W.cols()));
  for (Eigen::Index v = 0; v < W.rows(); ++v) {
    std::iota(order.begin(), order.end(), 0);
    std::nth_element(order.begin(), order.begin() + count, order.end(),
                     [&](int a, int b) { return W(v, a) > W(v, b); });
    for (auto it = order.begin() + count; it != order.end(); ++it) W(v, *it) = 0.0;
    W.row(v) /= W.row(v).sum();
  }
}

std::string joinIndices(const std::vector<int>& indices, std::size_t shown = 20) {
  std::string text;
  for (std::size_t i = 0; i < std::min(shown, indices.size()); ++i) text += (i ? ", " : "") + std::to_string(indices[i]);
  if (indices.size() > shown) text += ", ...";
  return text;
}

}  // namespace

HarmonicWeightSolver::HarmonicWeightSolver(HarmonicOptions options) : options_(options) {
  if (options_.maxInfluences < 0) throw Error("harmonic weights: max-influences must be 0 (all) or positive");
}

Eigen::MatrixXd HarmonicWeightSolver::solve(const Character& character, const Eigen::VectorXi& handles,
                                            const ProgressCallback& progress) {
  const auto start = Clock::now();
  auto stage = [&](double fraction, const char* name) {
    if (progress && !progress(fraction, name)) throw Cancelled();
  };
  report_ = HarmonicReport{};
  HarmonicReport r;
  const Mesh& mesh = character.mesh;
  const Eigen::Index n = mesh.vertexCount();
  const int K = character.skeleton.boneCount();
  checkInput(mesh.V, handles, K);
  r.vertices = static_cast<int>(n);
  r.bones = K;

  // Partition the vertices: fixed (handles), free (solved), and the vertices of
  // components without handles (decided afterwards).
  stage(0.0, "components");
  const Components components = laplacianComponents(mesh);
  std::vector<char> componentHasHandle(static_cast<std::size_t>(components.count), 0);
  for (Eigen::Index v = 0; v < n; ++v)
    if (handles(v) >= 0) componentHasHandle[components.label(v)] = 1;
  Eigen::VectorXi freeIndex = Eigen::VectorXi::Constant(n, -1), fixedIndex = Eigen::VectorXi::Constant(n, -1);
  std::vector<int> fixedBone, fixedVertices, freeVertices;
  std::vector<std::vector<int>> handleless(static_cast<std::size_t>(components.count));
  int freeCount = 0;
  for (Eigen::Index v = 0; v < n; ++v) {
    if (handles(v) >= 0) {
      fixedIndex(v) = static_cast<int>(fixedBone.size());
      fixedBone.push_back(handles(v));
      fixedVertices.push_back(static_cast<int>(v));
    } else if (componentHasHandle[components.label(v)]) {
      freeIndex(v) = freeCount++;
      freeVertices.push_back(static_cast<int>(v));
    } else {
      handleless[components.label(v)].push_back(static_cast<int>(v));
    }
  }

  stage(0.1, "Laplacian");
  auto t = Clock::now();
  const LaplacianBlocks blocks = cotangentLaplacianBlocks(mesh.V, mesh.F, freeIndex, fixedIndex);
  r.laplacianMs = millisecondsSince(t);

  stage(0.3, "factorization");
  t = Clock::now();
  SparseCholesky cholesky;
  cholesky.factor(blocks.Aff, "harmonic weights: cotangent Laplacian of the " + std::to_string(freeCount) +
                                  " free vertices");
  r.factorMs = millisecondsSince(t);

  // Right-hand sides -A_fc W_c, with W_c the 0/1 indicator of each bone's handle.
  stage(0.7, "solve");
  t = Clock::now();
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(freeCount, K);
  for (Eigen::Index c = 0; c < blocks.Afc.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(blocks.Afc, c); it; ++it)
      X(it.row(), fixedBone[c]) -= it.value();
  cholesky.solveInPlace(X);
  r.solveMs = millisecondsSince(t);

  if (!X.allFinite()) throw Error("harmonic weights: the solve produced non-finite weights");

  // Handle rows are exact (one-hot) and handle-less components copy other rows,
  // so only the solved rows can miss the partition of unity, leave [0, 1] or
  // have more than maxInfluences weights: check and fix those alone.
  stage(0.9, "assembling weights");
  r.unityErrorBeforeClamping = partitionOfUnityError(X);
  r.largestClampingViolation = clampAndRenormalize(X);
  keepLargestInfluences(X, options_.maxInfluences);
  r.unityErrorAfterClamping = partitionOfUnityError(X);
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(n, K);
  for (std::size_t c = 0; c < fixedVertices.size(); ++c) W(fixedVertices[c], fixedBone[c]) = 1.0;
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < freeCount; ++i) W(freeVertices[i], k) = X(i, k);
  std::vector<char> anchored(static_cast<std::size_t>(n), 0);
  for (Eigen::Index v = 0; v < n; ++v) anchored[v] = freeIndex(v) >= 0 || fixedIndex(v) >= 0;
  for (const auto& component : handleless) {
    if (component.empty()) continue;
    ++r.handlelessComponents;
    r.handlelessVertices += static_cast<int>(component.size());
    const int source = nearestAnchoredVertex(mesh.V, component, anchored);
    for (int v : component) W.row(v) = W.row(source);
  }
  if (r.handlelessComponents > 0)
    warn("harmonic weights: " + std::to_string(r.handlelessComponents) + " of " + std::to_string(components.count) +
         " connected components (" + std::to_string(r.handlelessVertices) +
         " vertices) contain no handle vertex; each takes the weights of the nearest vertex of a component with "
         "handles");

  const std::vector<int> counts = handleCounts(handles, K);
  for (int k = 0; k < K; ++k)
    if (counts[k] == 0) r.bonesWithoutHandles.push_back(k);
  if (!r.bonesWithoutHandles.empty())
    warn("harmonic weights: " + std::to_string(r.bonesWithoutHandles.size()) +
         " bone(s) have no handle vertex and get zero weight everywhere: " + joinIndices(r.bonesWithoutHandles));
  if (blocks.degenerateFaces > 0)
    warn("harmonic weights: skipped " + std::to_string(blocks.degenerateFaces) + " degenerate (zero-area) triangles");

  stage(1.0, "done");

  r.freeVertices = freeCount;
  r.handleVertices = static_cast<int>(fixedBone.size());
  r.components = components.count;
  r.degenerateFaces = blocks.degenerateFaces;
  r.totalMs = millisecondsSince(start);
  report_ = std::move(r);
  return W;
}

Statistics HarmonicWeightSolver::statistics() const {
  const HarmonicReport& r = report_;
  return {{"vertices", double(r.vertices)},
          {"bones", double(r.bones)},
          {"free vertices", double(r.freeVertices)},
          {"handle vertices", double(r.handleVertices)},
          {"bones without handles", double(r.bonesWithoutHandles.size())},
          {"connected components", double(r.components)},
          {"handle-less components", double(r.handlelessComponents)},
          {"handle-less component vertices", double(r.handlelessVertices)},
          {"degenerate faces", double(r.degenerateFaces)},
          {"partition of unity error before clamping", r.unityErrorBeforeClamping},
          {"largest clamping violation", r.largestClampingViolation},
          {"partition of unity error after clamping", r.unityErrorAfterClamping},
          {"laplacian ms", r.laplacianMs},
          {"factor ms", r.factorMs},
          {"solve ms", r.solveMs},
          {"total ms", r.totalMs}};
}

WeightSolverInfo HarmonicWeightSolver::info() {
  WeightSolverInfo info;
  info.name = "harmonic";
  info.description = "Harmonic weights: cotangent Laplace equation with the handles as Dirichlet constraints";
  info.parameters = {ParameterSpec::integer(
      "max-influences", 0, 0, 64,
      "Keep only the N largest weights per vertex and renormalize (production skinning stores 4 to 8); "
      "0 keeps all")};
  info.create = [](const ParameterSet& p) {
    HarmonicOptions options;
    options.maxInfluences = static_cast<int>(p.integer("max-influences"));
    return std::make_unique<HarmonicWeightSolver>(options);
  };
  return info;
}

}  // namespace skinning::plugins
