#pragma once
// An imported character in the course dataset layout (character.h: rest.obj,
// rest.skel, pose.dmat, rootpos.dmat, times.dmat, W.dmat), as `skinning convert`
// writes it.
//
// The layout holds one world translation (the primary root's) and rotations
// about the bones' heads. Weightless roots with exactly one child (an armature's
// helper joints above a translating hip) are folded into that root transform,
// which then holds their motion exactly. What the layout still cannot hold
// (other joints that translate, joints that scale, other roots that move apart)
// is left out and measured.
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skinning/character.h"

namespace skinning {

struct CourseLayout {
  Character character;             // the kept bones (skeleton, weights, names); animation: the frames below
  std::vector<int> keptBones;      // k bones of the source character, in order (bone i is source bone keptBones[i])
  Eigen::MatrixXd rotations;       // k*L x 4 [x y z w], frame-major: pose.dmat
  Eigen::MatrixXd rootPositions;   // L x 3 world positions of the primary root's head: rootpos.dmat
  Eigen::MatrixXd times;           // L x 1 seconds: times.dmat
  double lost = 0;                 // largest joint displacement (head or tail) the layout cannot hold
  std::set<std::string> lostWhat;  // "joints translate", "joints scale", "roots other than bone 0 move"
};

// The character's animation sampled at `times` (seconds of its default
// duration, increasing) in the course layout; handles (optional, #V) follow the
// kept bones (a folded bone's handles become -1). Needs an animation. The fold
// applies only to imported characters (with clips) that have weights.
CourseLayout courseLayout(const Character& source, const std::vector<double>& times,
                          Eigen::VectorXi* handles = nullptr);

}  // namespace skinning
