#pragma once
// Cross-sections: where a plane cuts a triangle mesh, as polylines in the
// plane, with the area each closed loop encloses, its perimeter and centroid.
// Used by the viewer's slice plane (twist collapse and joint bulging are judged
// on cross-sections), O(#F) per call.
//
// The plane is given by an orthonormal frame (origin, u, v, normal = u x v).
// A point p of the plane has the 2-D coordinates ((p - origin) . u,
// (p - origin) . v); areas are shoelace areas in these coordinates, i.e. true
// areas in the plane. planeFrame() builds the canonical frame of a point and a
// normal; a frame may also be moved rigidly (the viewer moves it with a bone),
// which keeps the 2-D coordinates of the same anatomy comparable.
//
// Vertices on the plane: every vertex is classified by its signed distance d =
// (p - origin) . normal, with d >= 0 counted as positive (above). The section is
// the boundary between the positive and the negative vertices: one point per
// edge whose end points are classified differently, so a face is crossed by 0
// or 2 edges and a closed manifold always gives closed loops, also when
// vertices lie exactly on the plane (their loop then passes through them;
// segments may have zero length, which changes neither area nor perimeter).
#include <vector>

#include <Eigen/Core>

namespace skinning {

// An orthonormal frame of a plane: origin in the plane, u and v spanning it,
// normal = u x v (all 3-vectors, unit length).
struct PlaneFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY(), normal = Eigen::Vector3d::UnitZ();
  // 2-D coordinates of a 3-D point projected onto the plane.
  Eigen::Vector2d toPlane(const Eigen::Vector3d& p) const;
  // The 3-D point of 2-D plane coordinates q.
  Eigen::Vector3d toWorld(const Eigen::Vector2d& q) const;
};

// The canonical frame of the plane through `point` with normal `normal` (any
// length > 0, Error otherwise): u = normalize(normal x e) with e the coordinate
// axis least aligned with the normal (x, then y, then z on ties), v = normal x u.
PlaneFrame planeFrame(const Eigen::Vector3d& point, const Eigen::Vector3d& normal);

// One connected piece of a cross-section.
struct SectionLoop {
  Eigen::MatrixXd points;  // n x 3 on the plane, in order along the piece
  Eigen::MatrixXd plane;   // n x 2 the same points in the frame's 2-D coordinates
  // Closed: the last point connects back to the first (points are not repeated).
  // Open: a chain between two boundary edges of the mesh (an open mesh, a hole).
  bool closed = false;
  double area = 0;       // |shoelace area| in the plane (closed loops; 0 for open chains)
  double perimeter = 0;  // length along the points (closed loops include the closing segment)
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // area centroid of a closed loop (of its points if the area is
                                                       // 0), the mean of the points of an open chain; 2-D coordinates
};

// The cross-section of the mesh V (#V x 3) with faces F (#F x 3, indices into
// V; Error otherwise) by the plane of `frame`: its loops and chains, empty where
// the plane misses the mesh. Where more than two faces share an edge (not a
// manifold), the pieces are still chains of segments, each segment used once.
std::vector<SectionLoop> crossSection(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const PlaneFrame& frame);

// Whether the 2-D point q lies inside the closed polygon P (n x 2), by the
// crossing number (even-odd rule); points on the boundary may fall either way.
bool insidePolygon(const Eigen::MatrixXd& P, const Eigen::Vector2d& q);

// The loop of `loops` around the 2-D point q: the closed loop with the smallest
// area that contains q (the arm, not the torso around it), else the closed loop
// whose polyline passes nearest to q (a section collapsed past q), else -1 (no
// closed loop).
int loopAround(const std::vector<SectionLoop>& loops, const Eigen::Vector2d& q);

}  // namespace skinning
