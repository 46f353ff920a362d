#pragma once
// Handle selector `cylinder` (assignment section 4.1, "a cylinder around the
// bone"): for each bone k with segment from head a to tail b, let d_k be the
// distance from the bone's midpoint to its nearest mesh vertex (the thickness
// of the limb around the bone; the distance from the whole segment would be
// ~0 for a bone whose end touches the surface, as at a finger tip or in the
// cylinder dataset). H_k is every vertex whose projection onto the bone's axis
// falls inside the segment and whose distance to the axis is at most radius * d_k. The ends of the cylinder that
// touch another bone (joints) are trimmed by `trim` times the bone length, so
// the handles of neighbouring bones do not meet at the joint; free ends (a
// finger tip) are not trimmed. A vertex claimed by several bones goes to the
// nearest one. A bone whose cylinder holds no vertex (a short bone, a coarse
// mesh) then takes the nearest free vertices unless `fill-empty` is off
// (fillEmptyBones in skinning/handle_claims.h). Where the handles of different
// bones touch (the palm, where bones run side by side), `separation` rings of
// vertices are freed on both sides (separateHandles), so that harmonic weights
// have a band to blend over instead of jumping from one bone to the next.
// Queries go through the kd-tree
// of skinning/geometry/bone_proximity.h.
//
// Input : V #V x 3 (character.mesh), bone segments (character.skeleton).
// Output: #V bone indices or -1.
#include "skinning/handle_claims.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct CylinderOptions {
  double radius = 2.0;    // cylinder radius relative to d_k (midpoint distance), >= 1
  double trim = 0.1;      // fraction of the bone length removed at each joint end, in [0, 0.45]
  bool fillEmpty = true;  // bones whose cylinder holds no vertex take the nearest free ones (fillEmptyBones)
  int separation = 2;     // edge rings freed where handles of different bones touch (separateHandles)
};

class CylinderHandleSelector : public HandleSelector {
 public:
  explicit CylinderHandleSelector(CylinderOptions options = {});
  // Throws Error for a mesh without vertices or a skeleton without bones; warns
  // about bones whose trimmed cylinder was empty (filled, or left empty).
  Eigen::VectorXi select(const Character& character) override;
  // What the last select() chose (per-bone counts, empty bones, contested
  // vertices, duration) and how many bone ends it trimmed as joints;
  // statistics() gives the same as named numbers ("trimmed joint ends" included).
  const SelectionReport& report() const { return report_; }
  int trimmedJointEnds() const { return trimmedJointEnds_; }
  Statistics statistics() const override;

  static HandleSelectorInfo info();

 private:
  CylinderOptions options_;
  SelectionReport report_;
  int trimmedJointEnds_ = 0;
};

}  // namespace skinning::plugins
