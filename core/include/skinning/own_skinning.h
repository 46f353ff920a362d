#pragma once
// The skinning a character came with, as its file's own viewers show it.
#include <Eigen/Core>

#include "skinning/animation.h"
#include "skinning/character.h"

namespace skinning {

// The character's own linear blend skinning at a pose: V_i = sum_k w_ik (A_k x_i)
// with the weights it came with (glTF/FBX skin, W.dmat), i.e. what the file's
// own viewers show (the glTF specification's formula); the ground truth of
// `skinning evaluate --poses reference` and of the viewer's "skin" reference.
// parameters: K bones. Returns #V x 3. Error when c.weights is unset or not #V x K.
Eigen::MatrixXd ownSkinning(const Character& c, const PoseParameters& parameters);

}  // namespace skinning
