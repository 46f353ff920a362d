#include "skinning/geometry/weight_problem.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <utility>

#include "skinning/character.h"
#include "skinning/error.h"
#include "skinning/geometry/laplacian.h"
#include "skinning/huge_pages.h"

namespace skinning {
namespace {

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

std::string joinIndices(const std::vector<int>& indices, std::size_t shown = 20) {
  std::string text;
  for (std::size_t i = 0; i < std::min(shown, indices.size()); ++i)
    text += (i ? ", " : "") + std::to_string(indices[i]);
  if (indices.size() > shown) text += ", ...";
  return text;
}

}  // namespace

void checkWeightProblem(const Mesh& mesh, const Eigen::VectorXi& handles, int boneCount, const std::string& who,
                        bool requireHandles) {
  const Eigen::Index vertexCount = mesh.V.rows();
  if (boneCount <= 0) throw Error(who + ": the skeleton has no bones");
  for (Eigen::Index v = 0; v < vertexCount; ++v)
    if (!mesh.V.row(v).allFinite()) throw Error(who + ": vertex " + std::to_string(v) + " has a non-finite coordinate");
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (Eigen::Index c = 0; c < mesh.F.cols(); ++c)
      if (mesh.F(f, c) < 0 || mesh.F(f, c) >= vertexCount)
        throw Error(who + ": face " + std::to_string(f) + " has vertex index " + std::to_string(mesh.F(f, c)) +
                    ", outside 0.." + std::to_string(vertexCount - 1));
  if (handles.size() != vertexCount)
    throw Error(who + ": " + std::to_string(handles.size()) + " handle entries for a mesh of " +
                std::to_string(vertexCount) + " vertices (one bone index or -1 per vertex)");
  for (Eigen::Index v = 0; v < handles.size(); ++v)
    if (handles(v) < -1 || handles(v) >= boneCount)
      throw Error(who + ": vertex " + std::to_string(v) + " is a handle of bone " + std::to_string(handles(v)) +
                  ", outside -1.." + std::to_string(boneCount - 1));
  if (requireHandles && (handles.array() < 0).all()) throw Error(who + ": no handle vertices (select handles first)");
}

int HandleSplit::handlelessVertexCount() const {
  int count = 0;
  for (const auto& c : handlelessComponents) count += static_cast<int>(c.size());
  return count;
}

HandleSplit splitByHandles(const Mesh& mesh, const Eigen::VectorXi& handles) {
  const Eigen::Index n = mesh.vertexCount();
  if (handles.size() != n) throw Error("splitByHandles: handles and vertices differ in number");
  const Components components = laplacianComponents(mesh);
  std::vector<char> componentHasHandle(static_cast<std::size_t>(components.count), 0);
  for (Eigen::Index v = 0; v < n; ++v)
    if (handles(v) >= 0) componentHasHandle[components.label(v)] = 1;
  HandleSplit s;
  s.components = components.count;
  s.freeIndex = Eigen::VectorXi::Constant(n, -1);
  s.fixedIndex = Eigen::VectorXi::Constant(n, -1);
  std::vector<std::vector<int>> handleless(static_cast<std::size_t>(components.count));
  for (Eigen::Index v = 0; v < n; ++v) {
    if (handles(v) >= 0) {
      s.fixedIndex(v) = static_cast<int>(s.fixedVertices.size());
      s.fixedBone.push_back(handles(v));
      s.fixedVertices.push_back(static_cast<int>(v));
    } else if (componentHasHandle[components.label(v)]) {
      s.freeIndex(v) = static_cast<int>(s.freeVertices.size());
      s.freeVertices.push_back(static_cast<int>(v));
    } else {
      handleless[components.label(v)].push_back(static_cast<int>(v));
    }
  }
  for (auto& c : handleless)
    if (!c.empty()) s.handlelessComponents.push_back(std::move(c));
  return s;
}

Eigen::MatrixXd timesFixedValues(const Eigen::SparseMatrix<double>& Afc, const HandleSplit& split, int boneCount) {
  if (Afc.cols() > static_cast<Eigen::Index>(split.fixedBone.size()))
    throw Error("timesFixedValues: the matrix has more columns than there are fixed vertices");
  // Column j of Afc goes to the column of its vertex's bone: O(nnz), where a
  // product with the one-hot #fixed x K matrix would touch all of it.
  Eigen::MatrixXd B;
  resizeLarge(B, Afc.rows(), boneCount);
  B.setZero();
  for (Eigen::Index j = 0; j < Afc.outerSize(); ++j) {
    double* column = B.col(split.fixedBone[static_cast<std::size_t>(j)]).data();
    for (Eigen::SparseMatrix<double>::InnerIterator it(Afc, j); it; ++it) column[it.row()] += it.value();
  }
  return B;
}

Eigen::MatrixXd assembleWeights(const Mesh& mesh, const HandleSplit& split, const Eigen::MatrixXd& X, int boneCount) {
  const Eigen::Index n = mesh.vertexCount();
  if (X.rows() != static_cast<Eigen::Index>(split.freeVertices.size()) || X.cols() != boneCount)
    throw Error("assembleWeights: the solved block is " + std::to_string(X.rows()) + " x " + std::to_string(X.cols()) +
                ", expected #free x K = " + std::to_string(split.freeVertices.size()) + " x " +
                std::to_string(boneCount));
  Eigen::MatrixXd W;
  resizeLarge(W, n, boneCount);
  W.setZero();
  for (std::size_t c = 0; c < split.fixedVertices.size(); ++c) W(split.fixedVertices[c], split.fixedBone[c]) = 1.0;
  for (int k = 0; k < boneCount; ++k)
    for (std::size_t i = 0; i < split.freeVertices.size(); ++i)
      W(split.freeVertices[i], k) = X(static_cast<Eigen::Index>(i), k);
  std::vector<char> anchored(static_cast<std::size_t>(n), 0);
  for (Eigen::Index v = 0; v < n; ++v) anchored[v] = split.freeIndex(v) >= 0 || split.fixedIndex(v) >= 0;
  for (const auto& component : split.handlelessComponents) {
    const int source = nearestAnchoredVertex(mesh.V, component, anchored);
    for (int v : component) W.row(v) = W.row(source);
  }
  return W;
}

double partitionOfUnityError(const Eigen::MatrixXd& W) {
  return W.rows() ? (rowSums(W).array() - 1.0).abs().maxCoeff() : 0.0;
}

double clampAndRenormalize(Eigen::MatrixXd& W) {
  if (W.size() == 0) return 0.0;
  const double violation = std::max({0.0, -W.minCoeff(), W.maxCoeff() - 1.0});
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

void warnAboutSplit(const HandleSplit& split, const Eigen::VectorXi& handles, int boneCount, int degenerateFaces,
                    const std::string& who) {
  if (!split.handlelessComponents.empty())
    warn(who + ": " + std::to_string(split.handlelessComponents.size()) + " of " + std::to_string(split.components) +
         " connected components (" + std::to_string(split.handlelessVertexCount()) +
         " vertices) contain no handle vertex; each takes the weights of the nearest vertex of a component with "
         "handles");
  std::vector<int> without;
  const std::vector<int> counts = handleCounts(handles, boneCount);
  for (int k = 0; k < boneCount; ++k)
    if (counts[k] == 0) without.push_back(k);
  if (!without.empty())
    warn(who + ": " + std::to_string(without.size()) +
         " bone(s) have no handle vertex and get zero weight everywhere: " + joinIndices(without));
  if (degenerateFaces > 0)
    warn(who + ": skipped " + std::to_string(degenerateFaces) + " degenerate (zero-area) triangles");
}

}  // namespace skinning
