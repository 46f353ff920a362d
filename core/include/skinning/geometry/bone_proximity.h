#pragma once
// Spatial queries between bone segments and the vertices of a mesh, answered
// by a kd-tree over the vertices (CGAL::Kd_tree with a point-to-segment
// distance), so a query visits only the part of the mesh near the bone instead
// of all #V vertices. Shared by the `geometric` and `cylinder` handle selectors.
// CGAL stays inside bone_proximity.cpp.
#include <memory>
#include <vector>

#include <Eigen/Core>

namespace skinning {

class BoneProximity {
 public:
  // V: #V x 3 vertex positions; builds the tree (O(#V log #V)).
  explicit BoneProximity(const Eigen::MatrixXd& V);
  ~BoneProximity();
  BoneProximity(const BoneProximity&) = delete;
  BoneProximity& operator=(const BoneProximity&) = delete;

  // Distance from the segment [a, b] to the nearest vertex (infinity without vertices).
  double nearestVertexDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  struct Hit {
    int vertex;       // row of V
    double distance;  // distance from the vertex to the segment
    double along;     // projection of the vertex onto the line ab: 0 at a, 1 at b
                      // (not clamped; outside [0, 1] beyond the segment's ends)
  };
  // Every vertex within `radius` (inclusive) of the segment [a, b], i.e. inside
  // the capsule of that radius around it, in no particular order.
  std::vector<Hit> verticesWithin(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) const;

  Eigen::Index vertexCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skinning
