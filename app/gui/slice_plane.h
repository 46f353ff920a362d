#pragma once
// The viewer's slice plane, as plain data (no widgets): where it lies, and the
// meshes that draw it. FrameComposer (frame_composer.h) cuts every view's mesh
// with it (core's crossSection, skinning/geometry/cross_section.h).
//
// The plane is defined in the selected bone's rest frame: through the point at
// `at` (0 = the head, the joint; 1 = the tail) along the bone, perpendicular to
// the bone, then tilted by `tiltA` degrees about the plane's u axis and `tiltB`
// degrees about its v axis (u, v: core's planeFrame of the bone's direction). In
// a pose it is moved with the bone's transform, so it cuts the same anatomy at
// rest and in the pose, and its 2-D coordinates (u, v) follow the bone: the rest
// and the posed sections overlay in the inset as the bone sees them.
#include <vector>

#include "skinning/geometry/cross_section.h"
#include "skinning/mesh.h"
#include "skinning/skeleton.h"

namespace skinning::gui {

inline constexpr double kMaxSliceTilt = 89.0;  // degrees, either angle

struct SliceSettings {
  bool on = false;
  double at = 0;                // along the selected bone, [0, 1] from head to tail
  double tiltA = 0, tiltB = 0;  // degrees in [-kMaxSliceTilt, kMaxSliceTilt]
};

// The plane at rest for `bone` of `skeleton` (a bone of zero length: the plane
// through its head perpendicular to z). bone must exist.
PlaneFrame restSlicePlane(const Skeleton& skeleton, int bone, const SliceSettings& settings);
// `rest` moved by the affine bone transform A (3 x 4, [linear | translation]):
// origin -> A origin; u, v -> the linear part applied and made orthonormal again
// (Gram-Schmidt, so a stretched pose keeps a true frame); normal = u x v.
PlaneFrame movedPlane(const PlaneFrame& rest, const Eigen::Matrix<double, 3, 4>& A);
// A square of the plane, centered at its origin, 2 halfSide wide, as 2 triangles.
Mesh planeSquare(const PlaneFrame& frame, double halfSide);
// A tube of `radius` with `sides` sides along every loop of `loops` (closed
// loops closed, open chains open): one mesh for drawing the outline.
Mesh sectionTubes(const std::vector<SectionLoop>& loops, double radius, int sides = 6);
// The largest |coordinate| of the points of `loop` in its plane (0 when empty):
// half the side of the square that holds it.
double halfExtent(const SectionLoop& loop);

}  // namespace skinning::gui
