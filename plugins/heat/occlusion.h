#pragma once
// Segment-against-surface occlusion queries for the `heat` weight solver: an
// axis-aligned bounding-box tree (CGAL::AABB_tree) over the mesh's triangles,
// asked whether a segment crosses any of them. CGAL stays inside occlusion.cpp.
#include <memory>
#include <vector>

#include <Eigen/Core>

namespace skinning::plugins {

class TriangleOcclusion {
 public:
  // V #V x 3, F #F x 3; triangles with skip[f] set (e.g. degenerate ones, #F
  // flags or empty for none) are left out. Builds the tree, O(#F log #F).
  TriangleOcclusion(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const std::vector<bool>& skip);
  ~TriangleOcclusion();
  TriangleOcclusion(const TriangleOcclusion&) = delete;
  TriangleOcclusion& operator=(const TriangleOcclusion&) = delete;

  // True if the closed segment [a, b] touches a kept triangle (exact predicates:
  // touching an edge or a vertex counts).
  bool blocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  // Triangles in the tree.
  int triangleCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skinning::plugins
