#pragma once
// Handle selector `geometric` (assignment section 4.1, "geometric selection"):
// for each bone k with segment s_k, let d_k be the distance from s_k to its
// nearest mesh vertex; H_k is every vertex v with dist(v, s_k) <= factor * d_k
// (a capsule around the bone; up to a relative 1e-9, so that the nearest vertex
// always qualifies). A vertex claimed by several bones goes to the
// nearest one, so handles are disjoint. Distances come from a kd-tree over the
// vertices (skinning/geometry/bone_proximity.h), not from a scan over all
// vertex-bone pairs. A bone left without vertex (nearer bones took them all)
// then takes the nearest free vertices unless `fill-empty` is off
// (fillEmptyBones in skinning/handle_claims.h).
//
// Input : V #V x 3 (character.mesh), bone segments (character.skeleton).
// Output: #V bone indices or -1.
#include "skinning/handle_claims.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct GeometricOptions {
  double factor = 1.5;    // capsule radius relative to d_k, >= 1 (1 keeps only the nearest vertices)
  bool fillEmpty = true;  // bones left without vertex take the nearest free ones (fillEmptyBones)
};

class GeometricHandleSelector : public HandleSelector {
 public:
  explicit GeometricHandleSelector(GeometricOptions options = {});
  // Throws Error for a mesh without vertices or a skeleton without bones.
  // Warns about bones that got no vertex by the capsule rule (possible only
  // when a nearer bone took all of theirs), filled or left empty.
  Eigen::VectorXi select(const Character& character) override;
  // What the last select() chose (per-bone counts, empty bones, contested
  // vertices, duration); statistics() gives the same as named numbers.
  const SelectionReport& report() const { return report_; }
  Statistics statistics() const override { return report_.statistics(); }

  static HandleSelectorInfo info();

 private:
  GeometricOptions options_;
  SelectionReport report_;
};

}  // namespace skinning::plugins
