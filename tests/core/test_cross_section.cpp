// Cross-sections (geometry/cross_section.h) against closed forms: a regular
// n-gon prism cut across (the n-gon's area and perimeter) and tilted (area /
// cos), a cube cut through its middle, through its vertices and along a face,
// two disjoint boxes (two loops; the one around a point), a sheet (an open
// chain), and a plane that misses the mesh.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "skinning/error.h"
#include "skinning/geometry/cross_section.h"

using namespace skinning;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct TestMesh {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
};

// A closed prism of n sides around the z axis, radius r, z in [z0, z1], with
// capped ends (a center vertex per cap). The sides are split into `rings` - 1
// bands.
TestMesh prism(int n, double r, double z0, double z1, int rings = 2) {
  TestMesh m;
  m.V.resize(n * rings + 2, 3);
  for (int k = 0; k < rings; ++k)
    for (int i = 0; i < n; ++i) {
      const double a = 2 * kPi * i / n;
      m.V.row(k * n + i) << r * std::cos(a), r * std::sin(a), z0 + (z1 - z0) * k / (rings - 1);
    }
  const int bottom = n * rings, top = bottom + 1;
  m.V.row(bottom) << 0, 0, z0;
  m.V.row(top) << 0, 0, z1;
  std::vector<Eigen::Vector3i> faces;
  for (int k = 0; k + 1 < rings; ++k)
    for (int i = 0; i < n; ++i) {
      const int a = k * n + i, b = k * n + (i + 1) % n, c = a + n, d = b + n;
      faces.emplace_back(a, b, d);
      faces.emplace_back(a, d, c);
    }
  for (int i = 0; i < n; ++i) {
    faces.emplace_back(bottom, (i + 1) % n, i);
    faces.emplace_back(top, (rings - 1) * n + i, (rings - 1) * n + (i + 1) % n);
  }
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) m.F.row(static_cast<Eigen::Index>(f)) = faces[f].transpose();
  return m;
}

// The box [lo, hi] as 12 triangles.
TestMesh box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TestMesh m;
  m.V.resize(8, 3);
  for (int c = 0; c < 8; ++c) m.V.row(c) << (c & 1 ? hi : lo).x(), (c & 2 ? hi : lo).y(), (c & 4 ? hi : lo).z();
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  return m;
}

TestMesh join(const TestMesh& a, const TestMesh& b) {
  TestMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  return m;
}

double ngonArea(int n, double r) { return 0.5 * n * r * r * std::sin(2 * kPi / n); }

TEST(CrossSection, PrismCutAcrossGivesTheRegularPolygon) {
  for (int n : {3, 7, 32}) {
    const double r = 0.8;
    const TestMesh m = prism(n, r, -1, 2, 4);
    const auto loops = crossSection(m.V, m.F, planeFrame(Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d(0, 0, 2)));
    ASSERT_EQ(loops.size(), 1u) << n;
    EXPECT_TRUE(loops[0].closed);
    EXPECT_NEAR(loops[0].area, ngonArea(n, r), 1e-12) << n;
    EXPECT_NEAR(loops[0].perimeter, 2 * n * r * std::sin(kPi / n), 1e-12) << n;
    EXPECT_NEAR(loops[0].centroid.norm(), 0.0, 1e-12);
    for (Eigen::Index i = 0; i < loops[0].points.rows(); ++i) EXPECT_NEAR(loops[0].points(i, 2), 0.3, 1e-12);
  }
}

TEST(CrossSection, TiltedCutScalesTheAreaByOneOverCosine) {
  const int n = 24;
  const double r = 0.5;
  const TestMesh m = prism(n, r, -3, 3);
  for (double degrees : {10.0, 35.0, 60.0}) {
    const double theta = degrees * kPi / 180;
    const Eigen::Vector3d normal(0, std::sin(theta), std::cos(theta));
    const auto loops = crossSection(m.V, m.F, planeFrame(Eigen::Vector3d(0, 0, 0.2), normal));
    ASSERT_EQ(loops.size(), 1u);
    EXPECT_NEAR(loops[0].area, ngonArea(n, r) / std::cos(theta), 1e-12) << degrees;
    // The centroid is where the axis meets the plane.
    EXPECT_NEAR(loops[0].centroid.norm(), 0.0, 1e-12);
  }
}

TEST(CrossSection, FrameIsOrthonormalAndMapsBothWays) {
  const PlaneFrame f = planeFrame(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0.3, -2, 0.5));
  EXPECT_NEAR(f.normal.norm(), 1, 1e-15);
  EXPECT_NEAR(f.u.dot(f.v), 0, 1e-15);
  EXPECT_NEAR(f.u.dot(f.normal), 0, 1e-15);
  EXPECT_NEAR((f.u.cross(f.v) - f.normal).norm(), 0, 1e-15);
  const Eigen::Vector2d q(0.7, -1.1);
  EXPECT_NEAR((f.toPlane(f.toWorld(q)) - q).norm(), 0, 1e-14);
  EXPECT_THROW(planeFrame(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), Error);
}

TEST(CrossSection, CubeThroughItsMiddleItsVerticesAndAlongAFace) {
  const TestMesh m = box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  auto cut = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    return crossSection(m.V, m.F, planeFrame(p, n));
  };
  auto middle = cut(Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d::UnitZ());
  ASSERT_EQ(middle.size(), 1u);
  EXPECT_NEAR(middle[0].area, 1.0, 1e-14);
  EXPECT_NEAR(middle[0].perimeter, 4.0, 1e-14);
  // Through two vertical edges (four vertices on the plane): the diagonal rectangle.
  auto diagonal = cut(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 1, 0));
  ASSERT_EQ(diagonal.size(), 1u);
  EXPECT_TRUE(diagonal[0].closed);
  EXPECT_NEAR(diagonal[0].area, std::sqrt(2.0), 1e-14);
  EXPECT_NEAR(diagonal[0].perimeter, 2 + 2 * std::sqrt(2.0), 1e-14);
  // The top face on the plane: its vertices count as above, so the loop is the top square.
  auto top = cut(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::UnitZ());
  ASSERT_EQ(top.size(), 1u);
  EXPECT_NEAR(top[0].area, 1.0, 1e-14);
  // The bottom face on the plane: every vertex is above, nothing is cut.
  EXPECT_TRUE(cut(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()).empty());
}

TEST(CrossSection, TwoBodiesGiveTwoLoopsAndThePointPicksItsOwn) {
  // A "torso" box and a thin "arm" box beside it, and a small box inside the torso.
  const TestMesh torso = box(Eigen::Vector3d(-2, -1, -1), Eigen::Vector3d(0, 1, 1));
  const TestMesh arm = box(Eigen::Vector3d(1, -0.25, -0.25), Eigen::Vector3d(3, 0.25, 0.25));
  const TestMesh inner = box(Eigen::Vector3d(-1.5, -0.1, -0.1), Eigen::Vector3d(-1.3, 0.1, 0.1));
  const TestMesh all = join(join(torso, arm), inner);
  const PlaneFrame frame = planeFrame(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  const auto loops = crossSection(all.V, all.F, frame);
  ASSERT_EQ(loops.size(), 3u);
  std::vector<double> areas;
  for (const auto& loop : loops) areas.push_back(loop.area);
  std::sort(areas.begin(), areas.end());
  EXPECT_NEAR(areas[0], 0.2 * 0.2, 1e-14);
  EXPECT_NEAR(areas[1], 2 * 0.5, 1e-14);
  EXPECT_NEAR(areas[2], 2 * 2, 1e-14);
  auto areaAround = [&](const Eigen::Vector3d& p) {
    const int i = loopAround(loops, frame.toPlane(p));
    return i < 0 ? -1.0 : loops[static_cast<std::size_t>(i)].area;
  };
  EXPECT_NEAR(areaAround(Eigen::Vector3d(2, 0, 0)), 1.0, 1e-14);       // in the arm
  EXPECT_NEAR(areaAround(Eigen::Vector3d(-0.5, 0, 0.5)), 4.0, 1e-14);  // in the torso
  EXPECT_NEAR(areaAround(Eigen::Vector3d(-1.4, 0, 0)), 0.04, 1e-14);   // the smallest loop around it
  EXPECT_NEAR(areaAround(Eigen::Vector3d(3.4, 0, 0)), 1.0, 1e-14);     // outside: the nearest loop (the arm)
  EXPECT_EQ(loopAround({}, Eigen::Vector2d::Zero()), -1);
}

TEST(CrossSection, OpenSheetGivesAnOpenChainAndAMissGivesNothing) {
  // A 2 x 1 sheet in the plane y = 0, split into 2 x 2 squares of triangles.
  TestMesh sheet;
  sheet.V.resize(9, 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) sheet.V.row(3 * j + i) << i, 0, 0.5 * j;
  sheet.F.resize(8, 3);
  int f = 0;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int a = 3 * j + i;
      sheet.F.row(f++) << a, a + 1, a + 4;
      sheet.F.row(f++) << a, a + 4, a + 3;
    }
  const auto loops = crossSection(sheet.V, sheet.F, planeFrame(Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d::UnitZ()));
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_FALSE(loops[0].closed);
  EXPECT_EQ(loops[0].area, 0.0);
  EXPECT_NEAR(loops[0].perimeter, 2.0, 1e-14);
  // The chain runs from one side to the other.
  const double x0 = loops[0].points(0, 0), x1 = loops[0].points(loops[0].points.rows() - 1, 0);
  EXPECT_NEAR(std::min(x0, x1), 0.0, 1e-14);
  EXPECT_NEAR(std::max(x0, x1), 2.0, 1e-14);
  EXPECT_EQ(loopAround(loops, Eigen::Vector2d::Zero()), -1);  // no closed loop to pick

  const TestMesh m = prism(8, 1, 0, 1);
  EXPECT_TRUE(crossSection(m.V, m.F, planeFrame(Eigen::Vector3d(0, 0, 5), Eigen::Vector3d::UnitZ())).empty());
  EXPECT_TRUE(crossSection(m.V, m.F, planeFrame(Eigen::Vector3d(3, 0, 0), Eigen::Vector3d::UnitX())).empty());
  Eigen::MatrixXi bad = m.F;
  bad(0, 0) = 1000;
  EXPECT_THROW(crossSection(m.V, bad, planeFrame(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ())), Error);
}

TEST(CrossSection, PointInPolygon) {
  Eigen::MatrixXd square(4, 2);
  square << 0, 0, 1, 0, 1, 1, 0, 1;
  EXPECT_TRUE(insidePolygon(square, Eigen::Vector2d(0.5, 0.5)));
  EXPECT_FALSE(insidePolygon(square, Eigen::Vector2d(1.5, 0.5)));
  EXPECT_FALSE(insidePolygon(square, Eigen::Vector2d(0.5, -0.1)));
  // A concave L: its notch is outside.
  Eigen::MatrixXd l(6, 2);
  l << 0, 0, 2, 0, 2, 1, 1, 1, 1, 2, 0, 2;
  EXPECT_TRUE(insidePolygon(l, Eigen::Vector2d(0.5, 1.5)));
  EXPECT_FALSE(insidePolygon(l, Eigen::Vector2d(1.5, 1.5)));
}

}  // namespace
