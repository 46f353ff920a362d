#include <gtest/gtest.h>

#include <set>

#include "skinning/error.h"
#include "skinning/geometry/subdivision.h"
#include "skinning/synthetic.h"

using namespace skinning;

TEST(Subdivision, OneLevelSplitsEveryTriangleIntoFourAtTheEdgeMidpoints) {
  Mesh quad;  // two triangles sharing the diagonal (0, 2)
  quad.V.resize(4, 3);
  quad.V << 0, 0, 0, 2, 0, 0, 2, 2, 0, 0, 2, 0;
  quad.F.resize(2, 3);
  quad.F << 0, 1, 2, 0, 2, 3;
  const Subdivision s = subdivideMidpoint(quad);
  ASSERT_EQ(s.edges.rows(), 5);  // 4 sides + the diagonal, shared once
  EXPECT_EQ(s.mesh.vertexCount(), 9);
  EXPECT_EQ(s.mesh.faceCount(), 8);
  EXPECT_TRUE(s.mesh.V.topRows(4).isApprox(quad.V));
  for (Eigen::Index e = 0; e < s.edges.rows(); ++e) {
    EXPECT_LT(s.edges(e, 0), s.edges(e, 1));
    EXPECT_TRUE(s.mesh.V.row(4 + e).isApprox(0.5 * (quad.V.row(s.edges(e, 0)) + quad.V.row(s.edges(e, 1)))));
  }
  // The area is kept and every child keeps its parent's orientation (+z).
  const Eigen::VectorXd before = doubleAreas(quad), after = doubleAreas(s.mesh);
  EXPECT_NEAR(after.sum(), before.sum(), 1e-12);
  for (Eigen::Index f = 0; f < s.mesh.faceCount(); ++f) {
    const Eigen::Vector3d a = s.mesh.V.row(s.mesh.F(f, 0)), b = s.mesh.V.row(s.mesh.F(f, 1)),
                          c = s.mesh.V.row(s.mesh.F(f, 2));
    EXPECT_NEAR((b - a).cross(c - a).z(), before(f / 4) / 4.0, 1e-12) << "face " << f;
  }
}

TEST(Subdivision, ClosedTubeKeepsItsTopologyAndCarriesHandlesAndExamples) {
  SyntheticCharacter tube = makeTube();
  Character c = tube.character;
  ExamplePose example;
  example.name = "eg0";
  example.V = 2.0 * c.mesh.V;
  example.pose = PoseParameters::rest(c.skeleton.boneCount());
  c.examples.push_back(example);
  Eigen::VectorXi handles = tube.handles;
  const Character s = subdivideCharacter(c, 2, &handles);
  const Eigen::Index V0 = c.mesh.vertexCount(), F0 = c.mesh.faceCount(), E0 = 3 * F0 / 2;  // closed: 3F = 2E
  const Eigen::Index V1 = V0 + E0, F1 = 4 * F0, E1 = 2 * E0 + 3 * F0;
  EXPECT_EQ(s.mesh.vertexCount(), V1 + E1);
  EXPECT_EQ(s.mesh.faceCount(), 4 * F1);
  EXPECT_EQ(s.mesh.vertexCount() - (2 * E1 + 3 * F1) + 4 * F1, V0 - E0 + F0);  // Euler characteristic
  ASSERT_EQ(handles.size(), s.mesh.vertexCount());
  EXPECT_TRUE(handles.head(V0) == tube.handles);
  // A midpoint is a handle vertex only between two vertices of the same bone.
  const Subdivision once = subdivideMidpoint(c.mesh);
  const Eigen::VectorXi h1 = handlesAtMidpoints(tube.handles, once.edges);
  for (Eigen::Index e = 0; e < once.edges.rows(); ++e) {
    const int a = tube.handles(once.edges(e, 0)), b = tube.handles(once.edges(e, 1));
    EXPECT_EQ(h1(V0 + e), a == b ? a : -1);
  }
  // The example is the subdivided example shape (here: twice the rest shape).
  ASSERT_EQ(s.examples.size(), 1u);
  EXPECT_LT((s.examples[0].V - 2.0 * s.mesh.V).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_THROW(subdivideCharacter(c, -1), Error);
  Eigen::VectorXi wrong(3);
  EXPECT_THROW(subdivideCharacter(c, 1, &wrong), Error);
}
