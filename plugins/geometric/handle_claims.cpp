#include "handle_claims.h"

#include <chrono>
#include <limits>

#include "bone_proximity.h"

namespace skinning::plugins {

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

Statistics SelectionReport::statistics() const {
  Statistics statistics{{"handle vertices", double(handleVertices)},
                        {"bones without handles", double(emptyBones.size())},
                        {"contested vertices", double(contested)},
                        {"select ms", milliseconds}};
  for (std::size_t k = 0; k < boneVertices.size(); ++k)
    statistics.emplace_back("bone " + std::to_string(k) + " vertices", double(boneVertices[k]));
  return statistics;
}

Eigen::VectorXi selectAroundBones(const Character& character, const std::string& selector,
                                  const BoneClaimer& claimBone, SelectionReport& report) {
  const auto start = std::chrono::steady_clock::now();
  const Eigen::MatrixXd& V = character.mesh.V;
  const Skeleton& skeleton = character.skeleton;
  const int boneCount = skeleton.boneCount();
  if (V.rows() == 0) throw Error(selector + " handles: the mesh has no vertices");
  if (boneCount == 0) throw Error(selector + " handles: the skeleton has no bones");

  const BoneProximity proximity(V);
  HandleClaims claims(V.rows());
  for (int k = 0; k < boneCount; ++k) claimBone(k, skeleton.heads().row(k), skeleton.tails().row(k), proximity, claims);

  report = SelectionReport{};
  report.boneVertices = handleCounts(claims.handles(), boneCount);
  report.contested = claims.contested();
  std::string empty;
  for (int k = 0; k < boneCount; ++k) {
    report.handleVertices += report.boneVertices[k];
    if (report.boneVertices[k] == 0) {
      report.emptyBones.push_back(k);
      empty += (empty.empty() ? "" : ", ") + std::to_string(k);
    }
  }
  if (!report.emptyBones.empty())
    warn(selector + " handles: " + std::to_string(report.emptyBones.size()) + " of " + std::to_string(boneCount) +
         " bones got no vertex: " + empty);
  report.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return claims.handles();
}

}  // namespace skinning::plugins
