#include "skinning/handle_claims.h"

#include "skinning/geometry/laplacian.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "skinning/geometry/bone_proximity.h"

namespace skinning {

HandleClaims::HandleClaims(Eigen::Index vertexCount)
    : bone_(Eigen::VectorXi::Constant(vertexCount, -1)),
      distance_(Eigen::VectorXd::Constant(vertexCount, std::numeric_limits<double>::infinity())),
      isContested_(static_cast<std::size_t>(vertexCount), 0) {}

void HandleClaims::claim(int vertex, int bone, double distance) {
  const int current = bone_(vertex);
  if (current >= 0 && current != bone && !isContested_[vertex]) {
    isContested_[vertex] = 1;
    ++contested_;
  }
  if (distance < distance_(vertex) || (distance == distance_(vertex) && (current < 0 || bone < current))) {
    bone_(vertex) = bone;
    distance_(vertex) = distance;
  }
}

bool isJoint(const Skeleton& skeleton, int bone, const Eigen::Vector3d& point, double tolerance) {
  for (int j = 0; j < skeleton.boneCount(); ++j)
    if (j != bone && ((skeleton.heads().row(j).transpose() - point).norm() <= tolerance ||
                      (skeleton.tails().row(j).transpose() - point).norm() <= tolerance))
      return true;
  return false;
}

std::vector<int> fillEmptyBones(const Eigen::MatrixXd& V, const Skeleton& skeleton, Eigen::VectorXi& handles) {
  const int boneCount = skeleton.boneCount();
  const std::vector<int> counts = handleCounts(handles, boneCount);
  std::vector<int> filled;
  for (int k = 0; k < boneCount; ++k) {
    if (counts[k] > 0) continue;
    const Eigen::Vector3d a = skeleton.heads().row(k).transpose(), b = skeleton.tails().row(k).transpose();
    const Eigen::Vector3d direction = b - a;
    const double squaredLength = direction.squaredNorm();
    const double tolerance = 1e-6 * std::sqrt(squaredLength);
    const double from = isJoint(skeleton, k, a, tolerance) ? 0.25 : -std::numeric_limits<double>::infinity();
    const double to = isJoint(skeleton, k, b, tolerance) ? 0.75 : std::numeric_limits<double>::infinity();
    // Distance of every free vertex to the segment, and whether it projects away from the joints.
    std::vector<std::pair<int, double>> awayFromJoints, anywhere;
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      if (handles(v) >= 0) continue;
      const Eigen::Vector3d p = V.row(v).transpose();
      const double along = squaredLength > 0 ? (p - a).dot(direction) / squaredLength : 0.0;
      const double distance = (p - (a + std::clamp(along, 0.0, 1.0) * direction)).norm();
      if (!std::isfinite(distance)) continue;
      anywhere.emplace_back(int(v), distance);
      if (along >= from && along <= to) awayFromJoints.emplace_back(int(v), distance);
    }
    const auto& candidates = awayFromJoints.empty() ? anywhere : awayFromJoints;
    if (candidates.empty()) continue;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& [v, distance] : candidates) nearest = std::min(nearest, distance);
    const double limit = nearest * 1.1 + 1e-12 * std::sqrt(squaredLength);
    for (const auto& [v, distance] : candidates)
      if (distance <= limit) handles(v) = k;
    filled.push_back(k);
  }
  return filled;
}

Statistics SelectionReport::statistics() const {
  Statistics statistics{{"handle vertices", double(handleVertices)},
                        {"bones without handles", double(emptyBones.size())},
                        {"bones filled with nearest vertices", double(filledBones.size())},
                        {"contested vertices", double(contested)},
                        {"vertices freed between bones", double(separated)},
                        {"select ms", milliseconds}};
  for (std::size_t k = 0; k < boneVertices.size(); ++k)
    statistics.emplace_back("bone " + std::to_string(k) + " vertices", double(boneVertices[k]));
  return statistics;
}

namespace {

std::string joined(const std::vector<int>& bones) {
  std::string text;
  for (int k : bones) text += (text.empty() ? "" : ", ") + std::to_string(k);
  return text;
}

}  // namespace

int separateHandles(Eigen::VectorXi& handles, const Eigen::MatrixXi& F, int rings) {
  if (rings <= 0) return 0;
  const std::vector<std::vector<int>> neighbours = vertexAdjacency(F, handles.size());
  std::vector<int> count(static_cast<std::size_t>(handles.size() ? handles.maxCoeff() + 1 : 0), 0);
  for (Eigen::Index v = 0; v < handles.size(); ++v)
    if (handles(v) >= 0) ++count[handles(v)];
  int freed = 0;
  std::vector<int> layer;  // vertices freed by the last pass
  for (int ring = 0; ring < rings; ++ring) {
    std::vector<int> next;
    for (Eigen::Index v = 0; v < handles.size(); ++v) {
      const int bone = handles(v);
      if (bone < 0) continue;
      bool free = false;
      for (int u : neighbours[v]) {
        // First pass: touching another bone's handle; later: next to a vertex just freed.
        if (ring == 0 ? (handles(u) >= 0 && handles(u) != bone) : handles(u) == -2) free = true;
        if (free) break;
      }
      if (free) next.push_back(static_cast<int>(v));
    }
    // Mark this pass (-2: freed now) after the scan, so both sides of a contact are freed alike.
    for (int& n : layer) handles(n) = -1;
    layer.clear();
    for (int v : next) {
      int& left = count[handles(v)];
      if (left <= 1) continue;  // a bone keeps its last vertex
      --left;
      handles(v) = -2;
      layer.push_back(v);
      ++freed;
    }
  }
  for (int v : layer) handles(v) = -1;
  return freed;
}

Eigen::VectorXi selectAroundBones(const Character& character, const std::string& selector, const BoneClaimer& claimBone,
                                  bool fillEmpty, SelectionReport& report, int separationRings) {
  const auto start = std::chrono::steady_clock::now();
  const Eigen::MatrixXd& V = character.mesh.V;
  const Skeleton& skeleton = character.skeleton;
  const int boneCount = skeleton.boneCount();
  if (V.rows() == 0) throw Error(selector + " handles: the mesh has no vertices");
  if (boneCount == 0) throw Error(selector + " handles: the skeleton has no bones");

  const BoneProximity proximity(V);
  HandleClaims claims(V.rows());
  for (int k = 0; k < boneCount; ++k) claimBone(k, skeleton.heads().row(k), skeleton.tails().row(k), proximity, claims);

  Eigen::VectorXi handles = claims.handles();
  report = SelectionReport{};
  report.separated = separateHandles(handles, character.mesh.F, separationRings);
  if (fillEmpty) report.filledBones = fillEmptyBones(V, skeleton, handles);
  report.boneVertices = handleCounts(handles, boneCount);
  report.contested = claims.contested();
  for (int k = 0; k < boneCount; ++k) {
    report.handleVertices += report.boneVertices[k];
    if (report.boneVertices[k] == 0) report.emptyBones.push_back(k);
  }
  const std::string ofAll = " of " + std::to_string(boneCount) + " bones ";
  if (!report.filledBones.empty())
    warn(selector + " handles: " + std::to_string(report.filledBones.size()) + ofAll +
         "got no vertex by their own rule and took the nearest free vertices instead: " + joined(report.filledBones));
  if (!report.emptyBones.empty())
    warn(selector + " handles: " + std::to_string(report.emptyBones.size()) + ofAll +
         "got no vertex: " + joined(report.emptyBones));
  report.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return handles;
}

}  // namespace skinning
