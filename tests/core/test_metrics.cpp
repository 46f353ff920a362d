// Per-vertex deformation metrics (core/metrics.h) against values worked out by
// hand and against brute-force per-vertex references.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "core_test_util.h"
#include "skinning/character.h"
#include "skinning/error.h"
#include "skinning/metrics.h"
#include "skinning/self_intersections.h"
#include "test_data.h"

using namespace skinning;
using skinning::test::throwsError;

namespace {

// The unit cube [0,1]^3: vertex i has x = bit 0, y = bit 1, z = bit 2 of the
// table below; 12 triangles, counter-clockwise seen from outside.
Eigen::MatrixXd cubeVertices() {
  Eigen::MatrixXd V(8, 3);
  V << 0, 0, 0,  //
      1, 0, 0,   //
      1, 1, 0,   //
      0, 1, 0,   //
      0, 0, 1,   //
      1, 0, 1,   //
      1, 1, 1,   //
      0, 1, 1;
  return V;
}

Eigen::MatrixXi cubeFaces() {
  Eigen::MatrixXi F(12, 3);
  F << 0, 2, 1, 0, 3, 2,  // z = 0, normal -z
      4, 5, 6, 4, 6, 7,   // z = 1, +z
      0, 1, 5, 0, 5, 4,   // y = 0, -y
      3, 7, 6, 3, 6, 2,   // y = 1, +y
      0, 4, 7, 0, 7, 3,   // x = 0, -x
      1, 2, 6, 1, 6, 5;   // x = 1, +x
  return F;
}

double triangleArea(const Eigen::MatrixXd& V, int a, int b, int c) {
  const Eigen::Vector3d p = V.row(a), q = V.row(b), r = V.row(c);
  return 0.5 * (q - p).cross(r - p).norm();
}

// Brute force, O(#V * #F): the one-ring area ratio of each vertex.
Eigen::VectorXd areaChangeReference(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& deformed,
                                    const Eigen::MatrixXi& F) {
  Eigen::VectorXd result = Eigen::VectorXd::Zero(rest.rows());
  for (int i = 0; i < rest.rows(); ++i) {
    double before = 0, after = 0;
    for (int f = 0; f < F.rows(); ++f)
      if (F(f, 0) == i || F(f, 1) == i || F(f, 2) == i) {
        before += triangleArea(rest, F(f, 0), F(f, 1), F(f, 2));
        after += triangleArea(deformed, F(f, 0), F(f, 1), F(f, 2));
      }
    if (before > 0) result(i) = after / before - 1;
  }
  return result;
}

// Brute force: for each vertex, every triangle containing it, both of its edges there.
Eigen::VectorXd edgeDistortionReference(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& deformed,
                                        const Eigen::MatrixXi& F) {
  Eigen::VectorXd result = Eigen::VectorXd::Zero(rest.rows());
  for (int i = 0; i < rest.rows(); ++i)
    for (int f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        if (F(f, k) != i) continue;
        for (int other : {F(f, (k + 1) % 3), F(f, (k + 2) % 3)}) {
          const double l0 = (rest.row(i) - rest.row(other)).norm();
          const double l = (deformed.row(i) - deformed.row(other)).norm();
          if (l0 > 0) result(i) = std::max(result(i), std::abs(l / l0 - 1));
        }
      }
  return result;
}

// A deterministic, non-rigid, non-degenerate wobble of every coordinate.
Eigen::MatrixXd wobbled(const Eigen::MatrixXd& V) {
  Eigen::MatrixXd W = V;
  for (int i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) W(i, k) = V(i, k) * (1.0 + 0.2 * std::sin(3.0 * i + k)) + 0.1 * std::cos(1.7 * i * k);
  return W;
}

void expectAllNear(const Eigen::VectorXd& actual, double expected, double tolerance) {
  for (Eigen::Index i = 0; i < actual.size(); ++i) EXPECT_NEAR(actual(i), expected, tolerance) << "vertex " << i;
}

void expectVectorsNear(const Eigen::VectorXd& actual, const Eigen::VectorXd& expected, double tolerance) {
  ASSERT_EQ(actual.size(), expected.size());
  for (Eigen::Index i = 0; i < actual.size(); ++i) EXPECT_NEAR(actual(i), expected(i), tolerance) << "vertex " << i;
}

}  // namespace

TEST(Metrics, VertexDistancesArePerRowEuclidean) {
  Eigen::MatrixXd A(4, 3), B(4, 3);
  A << 1, 1, 1, 0, 0, 0, 2, 2, 2, 0, 0, 0;
  B << 1, 1, 3, 3, 0, 4, 2, 2, 2, 0, -3, -4;
  const Eigen::VectorXd d = vertexDistances(A, B);
  ASSERT_EQ(d.size(), 4);
  EXPECT_DOUBLE_EQ(d(0), 2);
  EXPECT_DOUBLE_EQ(d(1), 5);  // 3-4-5
  EXPECT_DOUBLE_EQ(d(2), 0);
  EXPECT_DOUBLE_EQ(d(3), 5);
  EXPECT_EQ(vertexDistances(Eigen::MatrixXd(0, 3), Eigen::MatrixXd(0, 3)).size(), 0);
}

TEST(Metrics, SummaryGivesRmsMaxFirstMaxVertexAndPercentages) {
  Eigen::VectorXd d(4);
  d << 2, 5, 0, 5;
  const DistanceSummary s = summarizeDistances(d, 10.0);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt((4.0 + 25.0 + 0.0 + 25.0) / 4.0));
  EXPECT_DOUBLE_EQ(s.max, 5);
  EXPECT_EQ(s.maxVertex, 1);  // the first of the two largest
  EXPECT_DOUBLE_EQ(s.diagonal, 10);
  EXPECT_DOUBLE_EQ(s.rmsPercent(), 10.0 * std::sqrt(13.5));
  EXPECT_DOUBLE_EQ(s.maxPercent(), 50);

  const DistanceSummary noSize = summarizeDistances(d, 0.0);
  EXPECT_DOUBLE_EQ(noSize.max, 5);
  EXPECT_EQ(noSize.rmsPercent(), 0);
  EXPECT_EQ(noSize.maxPercent(), 0);

  const DistanceSummary zeros = summarizeDistances(Eigen::VectorXd::Zero(3), 1.0);
  EXPECT_EQ(zeros.max, 0);
  EXPECT_EQ(zeros.maxVertex, 0);  // a row even when nothing moved

  const DistanceSummary empty = summarizeDistances(Eigen::VectorXd(0), 2.0);
  EXPECT_EQ(empty.rms, 0);
  EXPECT_EQ(empty.max, 0);
  EXPECT_EQ(empty.maxVertex, -1);
  EXPECT_EQ(empty.diagonal, 2);
  EXPECT_EQ(empty.maxPercent(), 0);
}

TEST(Metrics, SummaryDoesNotHideNaN) {
  Eigen::VectorXd d(4);
  d << 1, std::numeric_limits<double>::quiet_NaN(), 3, std::numeric_limits<double>::quiet_NaN();
  const DistanceSummary s = summarizeDistances(d, 1.0);
  EXPECT_TRUE(std::isnan(s.rms));
  EXPECT_TRUE(std::isnan(s.max));
  EXPECT_EQ(s.maxVertex, 1);
}

TEST(Metrics, UnitCubeHasVolumeOneAndIsClosed) {
  const Eigen::MatrixXd V = cubeVertices();
  const Eigen::MatrixXi F = cubeFaces();
  EXPECT_NEAR(signedVolume(V, F), 1.0, 1e-15);
  EXPECT_TRUE(isClosedSurface(F));

  // Inward triangles: -1. Away from the origin: still 1 (closed surface).
  EXPECT_NEAR(signedVolume(V, F.rowwise().reverse().eval()), -1.0, 1e-15);
  const Eigen::MatrixXd moved = V.rowwise() + Eigen::RowVector3d(10, -20, 30);
  EXPECT_NEAR(signedVolume(moved, F), 1.0, 1e-10);

  // Two disjoint cubes (the second of side 2): closed, volume 1 + 8.
  Eigen::MatrixXd V2(16, 3);
  V2 << V, (2 * V).rowwise() + Eigen::RowVector3d(5, 0, 0);
  Eigen::MatrixXi F2(24, 3);
  F2 << F, F.array() + 8;
  EXPECT_TRUE(isClosedSurface(F2));
  EXPECT_NEAR(signedVolume(V2, F2), 9.0, 1e-12);
}

TEST(Metrics, OpenOrNonManifoldTrianglesAreNotClosed) {
  const Eigen::MatrixXi F = cubeFaces();
  const Eigen::MatrixXi missingOne = F.topRows(11);  // three edges now used once
  EXPECT_FALSE(isClosedSurface(missingOne));

  Eigen::MatrixXi duplicated(13, 3);  // three edges used three times
  duplicated << F, F.row(4);
  EXPECT_FALSE(isClosedSurface(duplicated));

  Eigen::MatrixXi single(1, 3);
  single << 0, 1, 2;
  EXPECT_FALSE(isClosedSurface(single));

  Eigen::MatrixXi collapsed(2, 3);  // edge {0,1} twice, but also the collapsed edge {1,1}
  collapsed << 0, 1, 1, 1, 0, 1;
  EXPECT_FALSE(isClosedSurface(collapsed));

  EXPECT_FALSE(isClosedSurface(Eigen::MatrixXi(0, 3)));
}

TEST(Metrics, CubeScaledByTwo) {
  const Eigen::MatrixXd rest = cubeVertices();
  const Eigen::MatrixXd deformed = 2.0 * rest;
  const Eigen::MatrixXi F = cubeFaces();
  EXPECT_NEAR(volumeRatio(rest, deformed, F), 8.0, 1e-14);
  const Eigen::VectorXd area = vertexAreaChange(rest, deformed, F);
  ASSERT_EQ(area.size(), 8);
  expectAllNear(area, 3.0, 1e-14);  // areas times 4
  const Eigen::VectorXd distortion = vertexEdgeDistortion(rest, deformed, F);
  ASSERT_EQ(distortion.size(), 8);
  expectAllNear(distortion, 1.0, 1e-14);  // every edge twice as long
  // Each vertex moves by its distance from the origin: 0, 1, sqrt 2 or sqrt 3.
  const Eigen::VectorXd d = vertexDistances(rest, deformed);
  EXPECT_DOUBLE_EQ(d(0), 0);
  EXPECT_DOUBLE_EQ(d(1), 1);
  EXPECT_DOUBLE_EQ(d(2), std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(d(6), std::sqrt(3.0));
}

TEST(Metrics, RigidMotionChangesNothingButPositions) {
  const Eigen::MatrixXd rest = cubeVertices();
  const Eigen::MatrixXi F = cubeFaces();
  const Eigen::Matrix3d R = skinning::test::about(Eigen::Vector3d(1, 2, -0.5), 37.0).toRotationMatrix();
  const Eigen::RowVector3d t(3, -2, 5);
  const Eigen::MatrixXd deformed = (rest * R.transpose()).rowwise() + t;
  expectAllNear(vertexAreaChange(rest, deformed, F), 0.0, 1e-12);
  expectAllNear(vertexEdgeDistortion(rest, deformed, F), 0.0, 1e-12);
  EXPECT_NEAR(volumeRatio(rest, deformed, F), 1.0, 1e-12);
  EXPECT_NEAR(vertexDistances(rest, deformed)(0), t.norm(), 1e-12);  // the origin only translates
}

TEST(Metrics, RightTriangleStretchedAlongX) {
  Eigen::MatrixXd rest(3, 3);
  rest << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  Eigen::MatrixXd deformed = rest;
  deformed.col(0) *= 2.0;
  Eigen::MatrixXi F(1, 3);
  F << 0, 1, 2;
  // Area 1/2 -> 1 for the only triangle, so every vertex doubles.
  expectAllNear(vertexAreaChange(rest, deformed, F), 1.0, 1e-15);
  // Edge 01: 1 -> 2 (distortion 1); edge 12: sqrt 2 -> sqrt 5; edge 20: 1 -> 1 (0).
  const double hypotenuse = std::sqrt(5.0) / std::sqrt(2.0) - 1.0;
  const Eigen::VectorXd distortion = vertexEdgeDistortion(rest, deformed, F);
  ASSERT_EQ(distortion.size(), 3);
  EXPECT_NEAR(distortion(0), 1.0, 1e-15);         // max(1, 0)
  EXPECT_NEAR(distortion(1), 1.0, 1e-15);         // max(1, 0.58)
  EXPECT_NEAR(distortion(2), hypotenuse, 1e-15);  // max(0.58, 0)
  EXPECT_NEAR(hypotenuse, 0.5811388300841898, 1e-15);
}

TEST(Metrics, CubeStretchedAlongX) {
  const Eigen::MatrixXd rest = cubeVertices();
  Eigen::MatrixXd deformed = rest;
  deformed.col(0) *= 2.0;
  const Eigen::MatrixXi F = cubeFaces();
  EXPECT_NEAR(volumeRatio(rest, deformed, F), 2.0, 1e-14);
  const Eigen::VectorXd area = vertexAreaChange(rest, deformed, F);
  // Vertex 0 has both triangles of the faces x = 0 (area kept), y = 0 and z = 0
  // (doubled): 3 -> 5. Vertex 1 has one triangle of y = 0 and of z = 0
  // (1/2 -> 1 each) and both of x = 1 (1 -> 1): 2 -> 3.
  EXPECT_NEAR(area(0), 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(area(1), 0.5, 1e-15);
  expectVectorsNear(area, areaChangeReference(rest, deformed, F), 1e-14);
  // Every vertex has an edge along x, which doubles.
  expectAllNear(vertexEdgeDistortion(rest, deformed, F), 1.0, 1e-15);
}

TEST(Metrics, MatchReferencesOnWobbledCube) {
  const Eigen::MatrixXd rest = cubeVertices();
  const Eigen::MatrixXd deformed = wobbled(rest);
  const Eigen::MatrixXi F = cubeFaces();
  const Eigen::VectorXd area = vertexAreaChange(rest, deformed, F);
  const Eigen::VectorXd distortion = vertexEdgeDistortion(rest, deformed, F);
  expectVectorsNear(area, areaChangeReference(rest, deformed, F), 1e-13);
  expectVectorsNear(distortion, edgeDistortionReference(rest, deformed, F), 1e-13);
  EXPECT_GT(area.cwiseAbs().minCoeff(), 1e-3);  // the wobble really changes every one-ring
  EXPECT_GT(distortion.minCoeff(), 1e-3);
  EXPECT_NEAR(volumeRatio(rest, deformed, F), signedVolume(deformed, F), 1e-14);  // rest volume 1
}

TEST(Metrics, VerticesWithoutTrianglesOrRestAreaGetZero) {
  // The cube plus vertex 8, in no triangle.
  Eigen::MatrixXd rest(9, 3);
  rest << cubeVertices(), Eigen::RowVector3d(5, 5, 5);
  const Eigen::MatrixXd deformed = 2.0 * rest;
  const Eigen::MatrixXi F = cubeFaces();
  const Eigen::VectorXd area = vertexAreaChange(rest, deformed, F);
  const Eigen::VectorXd distortion = vertexEdgeDistortion(rest, deformed, F);
  ASSERT_EQ(area.size(), 9);
  ASSERT_EQ(distortion.size(), 9);
  EXPECT_EQ(area(8), 0);
  EXPECT_EQ(distortion(8), 0);
  EXPECT_NEAR(area(7), 3.0, 1e-14);
  EXPECT_NEAR(distortion(7), 1.0, 1e-14);
  EXPECT_NEAR(vertexDistances(rest, deformed)(8), 5.0 * std::sqrt(3.0), 1e-14);  // it still moved
  EXPECT_NEAR(volumeRatio(rest, deformed, F), 8.0, 1e-14);

  // A collinear rest triangle has no area to compare with; its edges still count.
  Eigen::MatrixXd flat(3, 3), lifted(3, 3);
  flat << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  lifted << 0, 0, 0, 1, 1, 0, 2, 0, 0;
  Eigen::MatrixXi one(1, 3);
  one << 0, 1, 2;
  const Eigen::VectorXd flatArea = vertexAreaChange(flat, lifted, one);
  EXPECT_EQ(flatArea(0), 0);
  EXPECT_EQ(flatArea(1), 0);
  EXPECT_EQ(flatArea(2), 0);
  // Edges 01 and 12: 1 -> sqrt 2; edge 20: 2 -> 2.
  expectAllNear(vertexEdgeDistortion(flat, lifted, one), std::sqrt(2.0) - 1.0, 1e-15);
  EXPECT_TRUE(std::isnan(volumeRatio(flat, lifted, one)));  // no rest volume

  // Edge 01 has rest length 0 and is ignored: vertex 0 keeps only edge 20 (1 -> 1).
  Eigen::MatrixXd pinched(3, 3), opened(3, 3);
  pinched << 0, 0, 0, 0, 0, 0, 1, 0, 0;
  opened << 0, 0, 0, 0, 1, 0, 1, 0, 0;
  const Eigen::VectorXd d = vertexEdgeDistortion(pinched, opened, one);
  EXPECT_EQ(d(0), 0);
  EXPECT_NEAR(d(1), std::sqrt(2.0) - 1.0, 1e-15);  // edge 12: 1 -> sqrt 2
  EXPECT_NEAR(d(2), std::sqrt(2.0) - 1.0, 1e-15);
}

TEST(Metrics, VolumeRatioIsNaNForATinyRestVolume) {
  // A tetrahedron of volume 1e-14 inside a bounding box of diagonal ~1.7: below 1e-12 * diagonal^3.
  Eigen::MatrixXd rest(4, 3);
  rest << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 6e-14;
  Eigen::MatrixXi F(4, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  ASSERT_TRUE(isClosedSurface(F));
  EXPECT_NEAR(signedVolume(rest, F), 1e-14, 1e-20);
  EXPECT_TRUE(std::isnan(volumeRatio(rest, 2.0 * rest, F)));
  rest(3, 2) = 1.0;  // volume 1/6
  EXPECT_NEAR(signedVolume(rest, F), 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(volumeRatio(rest, 3.0 * rest, F), 27.0, 1e-13);
}

TEST(Metrics, InfluenceCountsWeightsStrictlyAboveTheThreshold) {
  Eigen::MatrixXd W(4, 4);
  W << 0.5, 0.5, 0, 0,               //
      1, 0, 0, 0,                    //
      0.25, 1e-7, 0.25, 0.5 - 1e-7,  //
      -0.2, 0.6, 0.6, 0;
  Eigen::VectorXi expected(4);
  expected << 2, 1, 3, 2;  // 1e-7 and -0.2 are below the default 1e-6
  EXPECT_EQ(influenceCounts(W), expected);
  expected << 0, 1, 0, 2;  // 0.5 is not above 0.5
  EXPECT_EQ(influenceCounts(W, 0.5), expected);
  expected << 4, 4, 4, 4;
  EXPECT_EQ(influenceCounts(W, -1.0), expected);
  EXPECT_EQ(influenceCounts(Eigen::MatrixXd(3, 0)), Eigen::VectorXi(Eigen::VectorXi::Zero(3)));
}

TEST(Metrics, BadShapesAndIndicesThrow) {
  const Eigen::MatrixXd V = cubeVertices();
  const Eigen::MatrixXi F = cubeFaces();
  const Eigen::MatrixXd fewer = V.topRows(7);
  EXPECT_TRUE(throwsError([&] { vertexDistances(V, fewer); }, "vertexDistances"));
  EXPECT_TRUE(throwsError([&] { vertexDistances(V.leftCols(2), V.leftCols(2)); }, "vertexDistances: A must be #V x 3"));
  EXPECT_TRUE(throwsError([&] { vertexAreaChange(V, fewer, F); }, "vertexAreaChange"));
  EXPECT_TRUE(throwsError([&] { vertexEdgeDistortion(fewer, V, F); }, "vertexEdgeDistortion"));
  EXPECT_TRUE(throwsError([&] { volumeRatio(V, fewer, F); }, "volumeRatio"));
  EXPECT_TRUE(throwsError([&] { signedVolume(V.leftCols(2), F); }, "signedVolume: V must be #V x 3"));

  Eigen::MatrixXi tooLarge = F;
  tooLarge(2, 1) = 8;
  EXPECT_TRUE(throwsError([&] { vertexAreaChange(V, V, tooLarge); }, "vertexAreaChange: face 2 has vertex index 8"));
  EXPECT_TRUE(throwsError([&] { vertexEdgeDistortion(V, V, tooLarge); }, "vertex index 8 outside [0, 8)"));
  EXPECT_TRUE(throwsError([&] { volumeRatio(V, V, tooLarge); }, "volumeRatio: face 2"));
  EXPECT_TRUE(throwsError([&] { signedVolume(V, tooLarge); }, "signedVolume: face 2"));
  Eigen::MatrixXi negative = F;
  negative(3, 0) = -1;
  EXPECT_TRUE(throwsError([&] { signedVolume(V, negative); }, "signedVolume: face 3 has vertex index -1"));
  EXPECT_TRUE(throwsError([&] { isClosedSurface(negative); }, "isClosedSurface: face 3 has negative vertex index -1"));

  const Eigen::MatrixXi quads = Eigen::MatrixXi::Zero(2, 4);
  EXPECT_TRUE(throwsError([&] { vertexAreaChange(V, V, quads); }, "F must be #F x 3"));
  EXPECT_TRUE(throwsError([&] { isClosedSurface(quads); }, "isClosedSurface: F must be #F x 3"));
}

TEST(SelfIntersections, PiercingTrianglesAreCountedAndACleanSurfaceHasNone) {
  // Two triangles, one piercing the other: both count; apart: none.
  Eigen::MatrixXd V(6, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.2, 0.2, -1, 0.2, 0.2, 1, 1, 1, 0;
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 3, 4, 5;
  EXPECT_EQ(selfIntersectingFaces(V, F), 2);
  V.bottomRows(3).col(0).array() += 5.0;
  EXPECT_EQ(selfIntersectingFaces(V, F), 0);
  // The default character at rest is a clean surface.
  const Character c = Character::load(test::projectDataDir() / "default");
  int skipped = -1;
  EXPECT_EQ(selfIntersectingFaces(c.mesh.V, c.mesh.F, &skipped), 0);
  EXPECT_EQ(skipped, 0);
}

namespace {

// A UV sphere of radius r about c: `rings` latitudes between the poles, `segments`
// longitudes; counter-clockwise seen from outside.
skinning::Mesh uvSphere(double r, const Eigen::RowVector3d& c, int rings, int segments) {
  skinning::Mesh m;
  m.V.resize(2 + rings * segments, 3);
  m.V.row(0) = c + Eigen::RowVector3d(0, 0, r);
  m.V.row(1) = c - Eigen::RowVector3d(0, 0, r);
  for (int a = 0; a < rings; ++a)
    for (int b = 0; b < segments; ++b) {
      const double theta = EIGEN_PI * (a + 1) / (rings + 1), phi = 2 * EIGEN_PI * b / segments;
      m.V.row(2 + a * segments + b) =
          c + r * Eigen::RowVector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    }
  std::vector<Eigen::RowVector3i> faces;
  auto at = [&](int a, int b) { return 2 + a * segments + (b % segments); };
  for (int b = 0; b < segments; ++b) {
    faces.emplace_back(0, at(0, b), at(0, b + 1));
    faces.emplace_back(1, at(rings - 1, b + 1), at(rings - 1, b));
    for (int a = 0; a + 1 < rings; ++a) {
      faces.emplace_back(at(a, b), at(a + 1, b), at(a + 1, b + 1));
      faces.emplace_back(at(a, b), at(a + 1, b + 1), at(a, b + 1));
    }
  }
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) m.F.row(static_cast<Eigen::Index>(f)) = faces[f];
  return m;
}

}  // namespace

// A sphere of radius r scaled by s about its centre moves every vertex by
// (s - 1) r along its radial direction u_i, so the deviation is (s - 1) r cos a_i,
// a_i the angle between u_i and the area-weighted normal n_i. Every triangle is
// inscribed in the sphere: its normal points from the centre to its circumcentre,
// which lies at distance rho_f (circumradius) from each of its corners, so it is
// within asin(rho_f / r) of u_i; a positive sum of vectors in that cone stays in
// it. Bound: |dev_i - (s - 1) r| <= |s - 1| r (1 - cos max_f asin(rho_f / r)).
TEST(Metrics, SignedDeviationOfAScaledSphereIsTheRadialGrowth) {
  const double r = 0.7;
  const Eigen::RowVector3d centre(0.3, -1.0, 2.0);
  const skinning::Mesh sphere = uvSphere(r, centre, 12, 24);
  std::vector<double> cone(static_cast<std::size_t>(sphere.V.rows()), 0.0);  // max asin(rho/r) per vertex
  for (Eigen::Index f = 0; f < sphere.F.rows(); ++f) {
    const Eigen::RowVector3d a = sphere.V.row(sphere.F(f, 0)), b = sphere.V.row(sphere.F(f, 1)),
                             c = sphere.V.row(sphere.F(f, 2));
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const double rho = (b - a).norm() * (c - b).norm() * (a - c).norm() / (4 * area);
    ASSERT_LT(rho, r);
    for (int k = 0; k < 3; ++k) {
      double& angle = cone[static_cast<std::size_t>(sphere.F(f, k))];
      angle = std::max(angle, std::asin(rho / r));
    }
  }
  for (const double s : {1.2, 0.75}) {
    SCOPED_TRACE(s);
    const Eigen::MatrixXd scaled = ((sphere.V.rowwise() - centre) * s).rowwise() + centre;
    const Eigen::VectorXd dev = skinning::signedDeviations(scaled, sphere.V, sphere.F);
    ASSERT_EQ(dev.size(), sphere.V.rows());
    for (Eigen::Index i = 0; i < dev.size(); ++i) {
      const double bound = std::abs(s - 1) * r * (1 - std::cos(cone[static_cast<std::size_t>(i)])) + 1e-12;
      EXPECT_NEAR(dev(i), (s - 1) * r, bound) << "vertex " << i;
      EXPECT_EQ(dev(i) > 0, s > 1) << "grown: outward (positive); shrunk: inward";
    }
    // The bound is tight enough to mean something: a few percent of the deviation.
    EXPECT_LT(*std::max_element(cone.begin(), cone.end()), 0.3);
  }
}

// A flat grid in z = 0 (counter-clockwise from +z, normals +z) translated by t:
// every vertex deviates by exactly t_z; a translation within the plane by 0.
TEST(Metrics, SignedDeviationOfATranslatedPlaneIsTheNormalComponent) {
  const int n = 5;
  Eigen::MatrixXd V(n * n, 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) V.row(y * n + x) << 0.25 * x, 0.5 * y, 0.0;
  Eigen::MatrixXi F(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const int a = y * n + x;
      F.row(f++) << a, a + 1, a + n + 1;
      F.row(f++) << a, a + n + 1, a + n;
    }
  const Eigen::MatrixXd up = V.rowwise() + Eigen::RowVector3d(0.3, -0.2, 0.125);
  const Eigen::VectorXd dev = skinning::signedDeviations(up, V, F);
  for (Eigen::Index i = 0; i < dev.size(); ++i) EXPECT_NEAR(dev(i), 0.125, 1e-15);
  const Eigen::MatrixXd down = V.rowwise() + Eigen::RowVector3d(0.0, 0.0, -0.5);
  EXPECT_NEAR(skinning::signedDeviations(down, V, F).maxCoeff(), -0.5, 1e-15);
  const Eigen::MatrixXd slid = V.rowwise() + Eigen::RowVector3d(1.0, 2.0, 0.0);
  EXPECT_NEAR(skinning::signedDeviations(slid, V, F).cwiseAbs().maxCoeff(), 0.0, 1e-15);
  EXPECT_THROW(skinning::signedDeviations(up.topRows(3), V, F), skinning::Error);
}

TEST(Metrics, WeightDifferencesPerBoneAndTotalVariation) {
  Eigen::MatrixXd A(3, 3), B(3, 3);
  A << 1, 0, 0, 0.5, 0.5, 0, 0.2, 0.3, 0.5;
  B << 0, 1, 0, 0.5, 0.5, 0, 0.1, 0.6, 0.3;
  const Eigen::VectorXd bone1 = skinning::weightDifferences(A, B, 1);
  EXPECT_DOUBLE_EQ(bone1(0), 1.0);
  EXPECT_DOUBLE_EQ(bone1(1), 0.0);
  EXPECT_NEAR(bone1(2), 0.3, 1e-15);
  const Eigen::VectorXd all = skinning::weightDifferences(A, B, -1);
  EXPECT_DOUBLE_EQ(all(0), 1.0) << "disjoint rows: the largest difference";
  EXPECT_DOUBLE_EQ(all(1), 0.0);
  EXPECT_NEAR(all(2), 0.5 * (0.1 + 0.3 + 0.2), 1e-15);
  EXPECT_THROW(skinning::weightDifferences(A, B.leftCols(2), 0), skinning::Error);
  EXPECT_THROW(skinning::weightDifferences(A, B, 3), skinning::Error);
}
