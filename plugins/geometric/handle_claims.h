#pragma once
// Shared by the distance-based handle selectors (`geometric`, `cylinder`):
// turning overlapping per-bone claims into disjoint handles, and reporting what
// was selected.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skinning/plugin/interfaces.h"

namespace skinning::plugins {

// Every bone claims vertices at some distance; a vertex claimed by several
// bones goes to the nearest one (the lower bone index on a tie).
class HandleClaims {
 public:
  explicit HandleClaims(Eigen::Index vertexCount);
  void claim(int vertex, int bone, double distance);
  // #V bone indices or -1.
  const Eigen::VectorXi& handles() const { return bone_; }
  // Vertices claimed by more than one bone.
  int contested() const { return contested_; }

 private:
  Eigen::VectorXi bone_;
  Eigen::VectorXd distance_;
  std::vector<char> isContested_;
  int contested_ = 0;
};

// The selection's numbers: "handle vertices", "bones without handles" and
// "bone k vertices" for each bone k. Warns (warn()) naming the bones that got
// no vertex, prefixed by `selector`.
Statistics reportSelection(const std::string& selector, const Eigen::VectorXi& handles, int boneCount);

}  // namespace skinning::plugins
