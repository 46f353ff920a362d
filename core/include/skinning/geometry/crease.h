#pragma once
// A crease measure of a triangle mesh: the angle between the normals of the
// two triangles on each side of an edge (0 for a flat edge, pi for a fold
// back onto itself). Skinning artifacts at joints (LBS's pinch on the inside of
// a bend, rigid weights' step) show as edges far sharper than at rest; the
// Delta Mush tests (plugins deltamush, ddm) compare it with the rest mesh.
//
//   V  #V x 3 vertex positions, F  #F x 3 triangles (indices into V)
//
// Only edges with exactly two triangles count (boundary and non-manifold edges
// are skipped), and an edge with a degenerate triangle (zero normal) gives 0.
#include <Eigen/Core>

namespace skinning {

// Per vertex: the largest crease angle (radians) over the counted edges
// incident to it; 0 for a vertex on none. Throws Error for an F that is not
// #F x 3, or an index outside [0, #V).
Eigen::VectorXd vertexCreaseAngles(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

}  // namespace skinning
