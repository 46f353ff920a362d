// The crease measure (geometry/crease.h): the angle between the normals of the
// two triangles of an edge, on hinges folded by known angles, a cube and a
// regular prism, and the edges it must skip.
#include <gtest/gtest.h>

#include <cmath>

#include "skinning/error.h"
#include "skinning/geometry/crease.h"

using namespace skinning;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Two triangles on the hinge A (0,0,0) - B (1,0,0): C = (0.5, 1, 0) on one side,
// and D on the other, rotated about the hinge by `fold` out of the plane.
// Oriented consistently (A B C and B A D), so a flat hinge has a crease of 0
// and the crease is the fold angle.
Eigen::MatrixXd hinge(double fold) {
  Eigen::MatrixXd V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -std::cos(fold), std::sin(fold);
  return V;
}
Eigen::MatrixXi hingeFaces() {
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 1, 0, 3;
  return F;
}

}  // namespace

TEST(Crease, AHingeFoldedByAnAngleHasThatCreaseOnItsEdge) {
  for (double degrees : {0.0, 10.0, 45.0, 90.0, 135.0, 170.0}) {
    const double fold = degrees * kPi / 180.0;
    const Eigen::VectorXd a = vertexCreaseAngles(hinge(fold), hingeFaces());
    ASSERT_EQ(a.size(), 4);
    EXPECT_NEAR(a(0), fold, 1e-12) << degrees << " degrees";
    EXPECT_NEAR(a(1), fold, 1e-12) << degrees << " degrees";
    // C and D lie only on boundary edges, which do not count.
    EXPECT_EQ(a(2), 0.0);
    EXPECT_EQ(a(3), 0.0);
  }
}

// A unit cube, two outward triangles per side: the 12 cube edges are 90-degree
// creases, the 6 diagonals flat, so every corner's largest crease is pi / 2.
TEST(Crease, EveryCornerOfACubeHasARightAngle) {
  Eigen::MatrixXd V(8, 3);
  for (int i = 0; i < 8; ++i) V.row(i) << (i & 1), (i >> 1 & 1), (i >> 2 & 1);
  Eigen::MatrixXi F(12, 3);
  F << 0, 2, 3, 0, 3, 1,  // z = 0, normal -z
      4, 5, 7, 4, 7, 6,   // z = 1, normal +z
      0, 1, 5, 0, 5, 4,   // y = 0, normal -y
      2, 6, 7, 2, 7, 3,   // y = 1, normal +y
      0, 4, 6, 0, 6, 2,   // x = 0, normal -x
      1, 3, 7, 1, 7, 5;   // x = 1, normal +x
  const Eigen::VectorXd a = vertexCreaseAngles(V, F);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(a(i), kPi / 2, 1e-12) << "corner " << i;
  // Flattened by a scale along z: still right angles (only directions matter) ...
  Eigen::MatrixXd squashed = V;
  squashed.col(2) *= 0.01;
  EXPECT_NEAR(vertexCreaseAngles(squashed, F).maxCoeff(), kPi / 2, 1e-12);
}

// An open regular prism of s sides (no caps): adjacent sides meet at 2 pi / s;
// the rim edges are boundary edges and the quads' diagonals are flat.
TEST(Crease, APrismOfSSidesHasCreasesOfTwoPiOverS) {
  for (int s : {3, 5, 8, 24}) {
    Eigen::MatrixXd V(2 * s, 3);
    for (int k = 0; k < s; ++k) {
      const double t = 2 * kPi * k / s;
      V.row(k) << std::cos(t), std::sin(t), 0.0;
      V.row(s + k) << std::cos(t), std::sin(t), 2.0;
    }
    Eigen::MatrixXi F(2 * s, 3);
    for (int k = 0; k < s; ++k) {
      const int a = k, b = (k + 1) % s, c = s + (k + 1) % s, d = s + k;
      F.row(2 * k) << a, b, c;
      F.row(2 * k + 1) << a, c, d;
    }
    const Eigen::VectorXd angles = vertexCreaseAngles(V, F);
    for (int v = 0; v < 2 * s; ++v) EXPECT_NEAR(angles(v), 2 * kPi / s, 1e-12) << s << " sides, vertex " << v;
  }
}

TEST(Crease, NonManifoldDegenerateAndUnusedVerticesGiveZero) {
  // A third triangle on the hinge's edge: the edge is non-manifold and skipped.
  Eigen::MatrixXd V(7, 3);
  V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, 0, 1, 0.5, -1, 0, 9, 9, 9, 2, 0, 0;
  Eigen::MatrixXi F(3, 3);
  F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  Eigen::VectorXd a = vertexCreaseAngles(V, F);
  EXPECT_EQ(a(0), 0.0);
  EXPECT_EQ(a(1), 0.0);
  EXPECT_EQ(a(5), 0.0) << "a vertex in no triangle";
  // A zero-area triangle (0, 1, 6: collinear) on the edge 0-1 with a real one: angle 0.
  Eigen::MatrixXi G(2, 3);
  G << 0, 1, 2, 1, 0, 6;
  a = vertexCreaseAngles(V, G);
  EXPECT_EQ(a(0), 0.0);
  EXPECT_EQ(a(1), 0.0);
  // The hinge with its second triangle flipped (inconsistent orientation): the
  // normals' angle is then pi minus the fold.
  Eigen::MatrixXi flipped = hingeFaces();
  flipped.row(1) << 0, 1, 3;
  EXPECT_NEAR(vertexCreaseAngles(hinge(0.3), flipped)(0), kPi - 0.3, 1e-12);
}

TEST(Crease, BadFacesAreErrors) {
  const Eigen::MatrixXd V = hinge(0.5);
  Eigen::MatrixXi F = hingeFaces();
  F(1, 2) = 4;
  EXPECT_THROW(vertexCreaseAngles(V, F), Error);
  F(1, 2) = -1;
  EXPECT_THROW(vertexCreaseAngles(V, F), Error);
  EXPECT_THROW(vertexCreaseAngles(V, Eigen::MatrixXi::Zero(2, 4)), Error);
  EXPECT_EQ(vertexCreaseAngles(V, Eigen::MatrixXi(0, 3)).size(), 4);
}
