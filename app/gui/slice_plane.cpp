#include "slice_plane.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace skinning::gui {

PlaneFrame restSlicePlane(const Skeleton& skeleton, int bone, const SliceSettings& settings) {
  const Eigen::Vector3d head = skeleton.heads().row(bone).transpose(), tail = skeleton.tails().row(bone).transpose();
  const Eigen::Vector3d axis = tail - head;
  PlaneFrame frame = planeFrame(head + settings.at * axis, axis.norm() > 0 ? axis : Eigen::Vector3d::UnitZ());
  const double degrees = M_PI / 180.0;
  const Eigen::Matrix3d tilt =
      (Eigen::AngleAxisd(settings.tiltB * degrees, frame.v) * Eigen::AngleAxisd(settings.tiltA * degrees, frame.u))
          .toRotationMatrix();
  frame.u = tilt * frame.u;
  frame.v = tilt * frame.v;
  frame.normal = tilt * frame.normal;
  return frame;
}

PlaneFrame movedPlane(const PlaneFrame& rest, const Eigen::Matrix<double, 3, 4>& A) {
  const Eigen::Matrix3d L = A.leftCols<3>();
  PlaneFrame f;
  f.origin = L * rest.origin + A.col(3);
  f.u = (L * rest.u).normalized();
  const Eigen::Vector3d v = L * rest.v;
  f.v = (v - v.dot(f.u) * f.u).normalized();
  f.normal = f.u.cross(f.v);
  return f;
}

Mesh planeSquare(const PlaneFrame& frame, double halfSide) {
  Mesh m;
  m.V.resize(4, 3);
  for (int c = 0; c < 4; ++c)
    m.V.row(c) = frame.toWorld(Eigen::Vector2d(c & 1 ? halfSide : -halfSide, c & 2 ? halfSide : -halfSide)).transpose();
  m.F.resize(2, 3);
  m.F << 0, 1, 3, 0, 3, 2;
  return m;
}

Mesh sectionTubes(const std::vector<SectionLoop>& loops, double radius, int sides) {
  Eigen::Index segments = 0;
  for (const SectionLoop& loop : loops)
    segments += loop.closed ? loop.points.rows() : std::max<Eigen::Index>(0, loop.points.rows() - 1);
  Mesh m;
  m.V.resize(2 * sides * segments, 3);
  m.F.resize(2 * sides * segments, 3);
  Eigen::Index vertex = 0, face = 0;
  for (const SectionLoop& loop : loops) {
    const Eigen::Index n = loop.points.rows();
    const Eigen::Index count = loop.closed ? n : n - 1;
    for (Eigen::Index i = 0; i < count; ++i) {
      const Eigen::Vector3d a = loop.points.row(i).transpose(), b = loop.points.row((i + 1) % n).transpose();
      const Eigen::Vector3d d = b - a;
      if (!(d.norm() > 0)) continue;  // a vertex on the plane: a segment of zero length
      const PlaneFrame across = planeFrame(a, d);
      for (int s = 0; s < sides; ++s) {
        const double angle = 2 * M_PI * s / sides;
        const Eigen::Vector3d offset = radius * (std::cos(angle) * across.u + std::sin(angle) * across.v);
        m.V.row(vertex + s) = (a + offset).transpose();
        m.V.row(vertex + sides + s) = (b + offset).transpose();
      }
      for (int s = 0; s < sides; ++s) {
        const int i0 = static_cast<int>(vertex) + s, i1 = static_cast<int>(vertex) + (s + 1) % sides;
        m.F.row(face++) << i0, i1, i1 + sides;
        m.F.row(face++) << i0, i1 + sides, i0 + sides;
      }
      vertex += 2 * sides;
    }
  }
  m.V.conservativeResize(vertex, 3);
  m.F.conservativeResize(face, 3);
  return m;
}

double halfExtent(const SectionLoop& loop) { return loop.plane.size() ? loop.plane.cwiseAbs().maxCoeff() : 0.0; }

}  // namespace skinning::gui
