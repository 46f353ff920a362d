#pragma once
// A skeleton: K bones, each a segment from head to tail, in a forest hierarchy.
//
//   heads, tails  K x 3  rest-pose positions of each bone's head and tail
//   parent        K      index of the parent bone, -1 for a root
//
// Any number of roots is allowed. The hierarchy is validated on construction:
// no cycles, at most one parent per bone, no edge naming a missing bone, no
// zero-length bone.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace skinning {

class Skeleton {
 public:
  Skeleton() = default;
  // edges: P x 2 list of (parent, child) bone indices. edgeLocations (optional, P
  // strings such as "rest.skel:12") prefix the error messages about each edge.
  // Throws Error (or FileError via the location prefix) on an invalid hierarchy.
  Skeleton(Eigen::MatrixXd heads, Eigen::MatrixXd tails, const Eigen::MatrixXi& edges,
           const std::vector<std::string>& edgeLocations = {});

  int boneCount() const { return static_cast<int>(heads_.rows()); }
  const Eigen::MatrixXd& heads() const { return heads_; }
  const Eigen::MatrixXd& tails() const { return tails_; }
  const Eigen::VectorXi& parents() const { return parent_; }
  int parent(int bone) const { return parent_(bone); }
  const std::vector<int>& roots() const { return roots_; }
  // The lowest-index root; the reference for world translation (rootpos.dmat).
  int primaryRoot() const { return roots_.empty() ? -1 : roots_.front(); }
  // Every bone after its parent.
  const std::vector<int>& topologicalOrder() const { return order_; }
  // P x 2 (parent, child) edges.
  Eigen::MatrixXi edges() const;

 private:
  Eigen::MatrixXd heads_, tails_;
  Eigen::VectorXi parent_;
  std::vector<int> roots_;
  std::vector<int> order_;
};

}  // namespace skinning
