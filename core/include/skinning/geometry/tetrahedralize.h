#pragma once
// Tetrahedral meshes of the solid a closed triangle surface bounds, made by
// TetGen (H. Si, "TetGen, a Delaunay-based quality tetrahedral mesh
// generator", ACM TOMS 2015). TetGen is AGPL-3.0-or-later, so it is not linked:
// the `tetgen` program (Debian package `tetgen`) runs as a separate process on
// files in a temporary folder, which keeps the project's own licence free of
// it. It runs as `tetgen -pYqzQ [-a<volume>]`: a piecewise linear complex (-p)
// whose surface is kept exactly (-Y: no Steiner point on the boundary, so
// every input vertex and triangle is in the output), quality interior points
// (-q, radius-edge ratio 2), zero-based indices (-z), quiet (-Q).
#include <functional>
#include <string>

#include <Eigen/Core>

namespace skinning {

struct TetrahedralizeOptions {
  double maxTetVolume = 0;  // -a: largest tetrahedron volume; 0 leaves it to the quality bound alone
};

struct TetMesh {
  Eigen::MatrixXd V;  // #V + #P + #S x 3: the surface's vertices, the given points, then TetGen's interior points
  Eigen::MatrixXi T;  // #T x 4 tetrahedra (indices into V)
};

// V #V x 3, F #F x 3: one or more closed, non-intersecting surfaces (every
// vertex of V used). points #P x 3: vertices to insert, strictly inside the
// solid and not on a surface vertex. keepGoing (optional) is asked every 20 ms
// while TetGen runs; false stops it and throws Cancelled.
// Returns the tetrahedral mesh; its first #V + #P rows are V and points, as
// given. Throws Error with TetGen's message when the program is missing, fails
// (e.g. on self-intersecting triangles), or drops or moves an input vertex.
TetMesh tetrahedralizeSurface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& points,
                              const TetrahedralizeOptions& options = {}, const std::function<bool()>& keepGoing = {});

}  // namespace skinning
