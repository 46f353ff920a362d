#pragma once
// Posing one bone by hand, and the stress poses that provoke the classic
// skinning artifacts (the candy wrapper of a twisted joint, the collapse of a
// bent elbow). Shared by the viewer's posing controls and by evaluations.
//
// A bone's own axes, in rest coordinates: `twist` along the bone (head to tail),
// `bend` and `side` perpendicular to it (bend = twist x up, with up the world
// axis least parallel to the bone; side = twist x bend). Rotations are applied
// in the bone's rest frame, before its animation rotation:
//   q_b <- q_b * R_twist(twist) * R_bend(bend) * R_side(side)   (about the head)
// so a twist spins the bone about its own axis whatever the animation does.
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "skinning/animation.h"
#include "skinning/skeleton.h"

namespace skinning {

struct BoneAxes {
  Eigen::Vector3d twist, bend, side;  // orthonormal, right-handed
};
// The axes of bone b (rest pose). A zero-length bone uses +y as its twist axis.
BoneAxes boneAxes(const Skeleton& skeleton, int bone);

// Angles (degrees) about a bone's own axes.
struct BoneRotation {
  double twist = 0, bend = 0, side = 0;
  bool isIdentity() const { return twist == 0 && bend == 0 && side == 0; }
};

// The local rotation R_twist * R_bend * R_side of bone b for these angles.
Eigen::Quaterniond boneRotation(const Skeleton& skeleton, int bone, const BoneRotation& angles);

// The angles of a rotation about bone b's own axes: boneRotation(skeleton, b,
// boneAngles(skeleton, b, q)) is q (up to sign, to rounding). Of the two
// decompositions, the one with the smaller sum of |angles|; each in (-180, 180].
BoneRotation boneAngles(const Skeleton& skeleton, int bone, const Eigen::Quaterniond& q);

// Applies per-bone edits (K entries, or empty: nothing) to `parameters` in place,
// as described above. Throws Error when `edits` is neither empty nor K long.
void applyBoneRotations(const Skeleton& skeleton, const std::vector<BoneRotation>& edits, PoseParameters& parameters);

// The stress test of one joint as a function of s in [0, 1] (clamped), from the
// rest pose: the first half twists bone `bone` from 0 to maxTwist degrees about
// its own axis, the second half untwists it and bends it from 0 to maxBend
// degrees (s = 0.5: full twist, no bend; s = 1: no twist, full bend).
PoseParameters stressPose(const Skeleton& skeleton, int bone, double s, double maxTwist = 180.0,
                          double maxBend = 150.0);

}  // namespace skinning
