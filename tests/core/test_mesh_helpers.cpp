// Small helpers for plugin authors: vertex adjacency, the uniform Laplacian,
// and looking up a statistic by name.
#include <gtest/gtest.h>

#include "skinning/error.h"
#include "skinning/geometry/laplacian.h"
#include "skinning/plugin/interfaces.h"
#include "skinning/synthetic.h"

using namespace skinning;

namespace {

// Two triangles sharing the edge 1-2, and vertex 4 in no triangle.
Eigen::MatrixXi twoTriangles() {
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 2, 1, 3;
  return F;
}

}  // namespace

TEST(MeshHelpers, VertexAdjacencyListsEachNeighbourOnce) {
  const auto adjacency = vertexAdjacency(twoTriangles(), 5);
  ASSERT_EQ(adjacency.size(), 5u);
  EXPECT_EQ(adjacency[0], (std::vector<int>{1, 2}));
  EXPECT_EQ(adjacency[1], (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(adjacency[2], (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(adjacency[3], (std::vector<int>{1, 2}));
  EXPECT_TRUE(adjacency[4].empty());
  EXPECT_THROW(vertexAdjacency(twoTriangles(), 3), Error);
}

TEST(MeshHelpers, UniformLaplacianIsTheGraphLaplacian) {
  const Eigen::MatrixXd L(uniformLaplacian(twoTriangles(), 5));
  Eigen::MatrixXd expected(5, 5);
  expected << -2, 1, 1, 0, 0,  //
      1, -3, 1, 1, 0,          //
      1, 1, -3, 1, 0,          //
      0, 1, 1, -2, 0,          //
      0, 0, 0, 0, 0;
  EXPECT_EQ(L, expected);
  // On the tube: symmetric, rows sum to zero, a constant is in the kernel.
  const Mesh tube = makeTube().character.mesh;
  const Eigen::SparseMatrix<double> T = uniformLaplacian(tube.F, tube.vertexCount());
  EXPECT_EQ((Eigen::MatrixXd(T) - Eigen::MatrixXd(T).transpose()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((T * Eigen::VectorXd::Ones(tube.vertexCount())).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(MeshHelpers, FindStatisticByName) {
  const Statistics s = {{"bind ms", 3.5}, {"influences per vertex", 2.0}, {"bind ms", 9.0}};
  ASSERT_TRUE(findStatistic(s, "influences per vertex").has_value());
  EXPECT_EQ(*findStatistic(s, "influences per vertex"), 2.0);
  EXPECT_EQ(*findStatistic(s, "bind ms"), 3.5) << "the first of repeated names";
  EXPECT_FALSE(findStatistic(s, "missing").has_value());
}
