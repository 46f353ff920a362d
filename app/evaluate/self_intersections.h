#pragma once
// Self-intersections of a deformed surface (CGAL's
// Polygon_mesh_processing::self_intersections, a box-intersection sweep over the
// triangles). CGAL stays in self_intersections.cpp.
#include <Eigen/Core>

namespace skinning::evaluation {

// The number of triangles of F (over the positions V, #V x 3) that intersect
// another triangle they share no vertex or edge with. Triangles the halfedge
// structure cannot hold (non-manifold edges, repeated vertices) are left out of
// the test; `skipped` (optional) receives their number.
int selfIntersectingFaces(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int* skipped = nullptr);

}  // namespace skinning::evaluation
