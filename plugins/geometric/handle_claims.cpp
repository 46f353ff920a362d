#include "handle_claims.h"

#include <limits>
#include <vector>

#include "skinning/character.h"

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

Statistics reportSelection(const std::string& selector, const Eigen::VectorXi& handles, int boneCount) {
  const std::vector<int> counts = handleCounts(handles, boneCount);
  Statistics statistics;
  std::string empty;
  int emptyCount = 0, total = 0;
  for (int k = 0; k < boneCount; ++k) {
    total += counts[k];
    if (counts[k] == 0) {
      empty += (empty.empty() ? "" : ", ") + std::to_string(k);
      ++emptyCount;
    }
  }
  statistics.emplace_back("handle vertices", double(total));
  statistics.emplace_back("bones without handles", double(emptyCount));
  for (int k = 0; k < boneCount; ++k) statistics.emplace_back("bone " + std::to_string(k) + " vertices", counts[k]);
  if (emptyCount > 0)
    warn(selector + " handles: " + std::to_string(emptyCount) + " of " + std::to_string(boneCount) +
         " bones got no vertex: " + empty);
  return statistics;
}

}  // namespace skinning::plugins
