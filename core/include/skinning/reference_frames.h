#pragma once
// The frames at which a character's animation is compared with its own skin:
// what `skinning evaluate`'s `animation` and `reference` pose sets play, and
// what the `fit` weight solver fits when a character has no example shapes.
#include <vector>

#include "skinning/character.h"

namespace skinning {

// Samples of an imported clip (Animation::clip()): this many, evenly spaced.
inline constexpr int kClipReferenceSamples = 30;

// The reference poses of `animation`: for a clip, kClipReferenceSamples poses at
// t_l = D * l / (kClipReferenceSamples - 1), l = 0..29, D = defaultDuration()
// (both ends included); for a course animation, each of its L frames.
std::vector<PoseParameters> referencePoses(const Animation& animation);

// The character's own linear blend skinning at `parameters`: vertex i at
// sum_k w_ik (A_k [x_i; 1]) with the weights the character came with
// (Character::weights, #V x K; glTF/FBX skins, W.dmat) and A_k the 3 x 4 bone
// matrices of forwardKinematics: what the file's own viewers show (the glTF
// specification's formula). Returns #V x 3. Requires c.weights.
Eigen::MatrixXd ownSkinning(const Character& c, const PoseParameters& parameters);

}  // namespace skinning
