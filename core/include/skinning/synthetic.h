#pragma once
// Procedural rigged characters: used for the project's default character
// (data/), for analytic tests and for benchmarks that must not depend on
// ../shared.
//
// makeTube builds a closed tube (a cylinder with flat, fanned caps) along +x from
// x = 0 to x = length, with a chain of `bones` equal bones on its axis (bone k
// from x = k*length/bones to (k+1)*length/bones, parent k-1). Handles: the rings
// in the middle `handleFraction` of each bone. The animation bends every joint
// about +z by angles that follow a sine wave over `frames` reference frames.
#include "skinning/character.h"

namespace skinning {

struct TubeOptions {
  int bones = 4;
  int ringsPerBone = 12;
  int sides = 24;
  double length = 4.0;
  double radius = 0.35;
  // Radius grows by this fraction at the middle of each bone (0: a plain cylinder),
  // so the segments show where the joints are.
  double bulge = 0.0;
  double handleFraction = 0.3;
  int frames = 5;
  double maxBendDegrees = 60.0;
};

struct SyntheticCharacter {
  Character character;      // mesh, skeleton, animation (directory empty)
  Eigen::VectorXi handles;  // #V bone index or -1
};

SyntheticCharacter makeTube(const TubeOptions& options = {});

}  // namespace skinning
