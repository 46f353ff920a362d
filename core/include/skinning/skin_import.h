#pragma once
// What every character reader (glTF, FBX, Collada, ...) needs to turn a file's
// skin into the framework's Character, in one place so the formats agree
// (the rules are documented in docs/formats.md).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skinning/skeleton.h"

namespace skinning {

// The bones of a skin whose joints are nodes of a hierarchy.
//   heads       K x 3 bind-space joint positions
//   axisY       K unit bind-space +Y axes of the joints (leaf tails point along them)
//   jointNodes  K node indices (bone k is node jointNodes[k]), each at most once
//   nodeParent  the parent of every node, -1 for roots
//   V           #V x 3 rest positions (the scale of "same place" and of root tails)
// Parent of bone k: its nearest ancestor node that is a joint. Tail: the head of
// its first child bone not at its own head (closer than 1e-6 of the scale), else
// along +Y by half the parent bone's length, or by 10% of the scale (never zero).
// boneParent (optional) receives the K parents. Throws Error for a node used by
// two joints and for a skeleton the Skeleton class refuses.
Skeleton skeletonFromJoints(const Eigen::MatrixXd& heads, const std::vector<Eigen::Vector3d>& axisY,
                            const std::vector<int>& jointNodes, const std::vector<int>& nodeParent,
                            const Eigen::MatrixXd& V, std::vector<int>* boneParent = nullptr);

struct SkinWeightReport {
  int renormalized = 0;  // rows whose sum differed from 1 by more than the tolerance
  int unweighted = 0;    // rows without any weight, bound to the nearest head
  double worstSum = 1;   // the row sum farthest from 1 among the renormalized
  // One-line findings for warn() ("N of M vertices ..."), empty when none.
  std::vector<std::string> findings(Eigen::Index vertexCount) const;
};

// Makes every row of W (#V x K) sum to 1: rows are divided by their sum; rows
// without weight get weight 1 on the bone whose head (K x 3) is nearest to the
// vertex (V #V x 3). Throws Error when a row's sum is not finite.
// Two bind (or offset) matrices the same within float32 noise: relative 1e-5
// for the linear part, and for the translation relative to the larger of the
// translations and the linear part. Readers merge skins by it.
bool sameBindMatrix(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b);

// A 4 x 4 matrix for messages, row by row: "[a b c d; e f g h; ...]" (9 digits).
std::string matrixText(const Eigen::Matrix4d& m);

SkinWeightReport normalizeSkinWeights(const Eigen::MatrixXd& V, const Eigen::MatrixXd& heads, Eigen::MatrixXd& W,
                                      double tolerance = 1e-3);

}  // namespace skinning
