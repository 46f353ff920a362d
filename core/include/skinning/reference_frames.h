#pragma once
// The frames at which a character's animation is compared with its own skin:
// what `skinning evaluate`'s `animation` and `reference` pose sets play, and
// what the `fit` weight solver fits when a character has no example shapes.
#include <vector>

#include "skinning/character.h"
#include "skinning/own_skinning.h"

namespace skinning {

// Samples of an imported clip (Animation::clip()): this many, evenly spaced.
inline constexpr int kClipReferenceSamples = 30;

// The reference poses of `animation`: for a clip, kClipReferenceSamples poses at
// t_l = D * l / (kClipReferenceSamples - 1), l = 0..29, D = defaultDuration()
// (both ends included); for a course animation, each of its L frames.
std::vector<PoseParameters> referencePoses(const Animation& animation);

// The character's own skinning at a pose: ownSkinning (skinning/own_skinning.h).

}  // namespace skinning
