#pragma once
// Self-intersections of a deformed surface (CGAL's
// Polygon_mesh_processing::self_intersections, a box-intersection sweep over the
// triangles, O(#F log #F); 13 ms for the hand's 9,556 triangles, 51 ms for
// context-aware's 36,902: bench_evaluation --benchmark_filter=BM_SelfIntersectingFaces). CGAL
// stays in core/src/geometry/self_intersections.cpp. A deformed surface that
// passes through itself encloses no meaningful volume: the evaluation harness
// and the viewer flag such poses beside their volume.
#include <vector>

#include <Eigen/Core>

namespace skinning {

// The number of triangles of F (over the positions V, #V x 3) that intersect
// another triangle they share no vertex or edge with. Triangles the halfedge
// structure cannot hold (non-manifold edges, repeated vertices) are left out of
// the test; `skipped` (optional) receives their number.
int selfIntersectingFaces(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int* skipped = nullptr);

// The same triangles, by row of F, ascending: to tell the crossings a
// deformation made from those the rest mesh already has (big_vegas's rest
// mesh crosses itself in many places).
std::vector<int> selfIntersectingFaceList(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int* skipped = nullptr);

// The triangles a deformation made cross: those crossing another one at V that
// do not at rest. The rest mesh's own crossings are found
// once, at construction. Used by the evaluation harness and the viewer's
// volume readout, so both count the same faces.
// rest #V x 3, F #F x 3; V #V x 3.
class SelfIntersectionMeter {
 public:
  SelfIntersectionMeter(const Eigen::MatrixXd& rest, const Eigen::MatrixXi& F);
  int operator()(const Eigen::MatrixXd& V) const;
  const std::vector<int>& restCrossings() const { return rest_; }

 private:
  Eigen::MatrixXi F_;
  std::vector<int> rest_;  // ascending
};

}  // namespace skinning
