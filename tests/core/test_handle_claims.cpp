// The helpers the distance-based handle selectors share (core):
// BoneProximity (kd-tree queries against brute force) and fillEmptyBones (the
// fallback for bones whose own rule selects nothing, e.g. a coarse glTF tube).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "skinning/geometry/bone_proximity.h"
#include "skinning/geometry/laplacian.h"
#include "skinning/handle_claims.h"
#include "test_data.h"

using namespace skinning;

namespace {

double segmentDistance(const Eigen::RowVector3d& p, const Eigen::RowVector3d& a, const Eigen::RowVector3d& b) {
  const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (p - (a + t * (b - a))).norm();
}

// An open tube along +z with `rings` rings of `sides` vertices at z = 0, 1, ...
// (ring r is vertices r*sides ... r*sides+sides-1), radius 1.
Mesh ringTube(int rings, int sides) {
  Mesh mesh;
  mesh.V.resize(rings * sides, 3);
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < sides; ++s) {
      const double angle = 2 * M_PI * s / sides;
      mesh.V.row(r * sides + s) << std::cos(angle), std::sin(angle), r;
    }
  mesh.F.resize(2 * (rings - 1) * sides, 3);
  int f = 0;
  for (int r = 0; r + 1 < rings; ++r)
    for (int s = 0; s < sides; ++s) {
      const int a = r * sides + s, b = r * sides + (s + 1) % sides;
      mesh.F.row(f++) << a, b, a + sides;
      mesh.F.row(f++) << b, b + sides, a + sides;
    }
  return mesh;
}

Skeleton chain(const std::vector<double>& z) {
  const int bones = int(z.size()) - 1;
  Eigen::MatrixXd heads(bones, 3), tails(bones, 3);
  Eigen::MatrixXi edges(bones - 1, 2);
  for (int k = 0; k < bones; ++k) {
    heads.row(k) << 0.001 * k, 0, z[k];  // slightly off the axis, as real rigs are
    tails.row(k) << 0.001 * (k + 1), 0, z[k + 1];
    if (k > 0) edges.row(k - 1) << k - 1, k;
  }
  return Skeleton(heads, tails, edges);
}

std::set<int> bonesVertices(const Eigen::VectorXi& H, int bone) {
  std::set<int> vertices;
  for (Eigen::Index v = 0; v < H.size(); ++v)
    if (H(v) == bone) vertices.insert(int(v));
  return vertices;
}

std::set<int> ring(int r, int sides) {
  std::set<int> vertices;
  for (int s = 0; s < sides; ++s) vertices.insert(r * sides + s);
  return vertices;
}

}  // namespace

TEST(BoneProximity, AgreesWithBruteForceOnRandomSegments) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  const Eigen::MatrixXd& V = hand->mesh.V;
  const BoneProximity proximity(V);
  std::mt19937 random(3);
  std::uniform_real_distribution<double> coordinate(-0.6, 0.6);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d a(coordinate(random), coordinate(random), coordinate(random));
    const Eigen::Vector3d b(coordinate(random), coordinate(random), coordinate(random));
    double nearest = std::numeric_limits<double>::infinity();
    for (Eigen::Index v = 0; v < V.rows(); ++v) nearest = std::min(nearest, segmentDistance(V.row(v), a, b));
    EXPECT_NEAR(proximity.nearestVertexDistance(a, b), nearest, 1e-12);
    const double radius = 2.0 * nearest + 0.01;
    std::set<int> expected, found;
    for (Eigen::Index v = 0; v < V.rows(); ++v)
      if (segmentDistance(V.row(v), a, b) <= radius) expected.insert(int(v));
    for (const auto& hit : proximity.verticesWithin(a, b, radius)) {
      found.insert(hit.vertex);
      EXPECT_NEAR(hit.distance, segmentDistance(V.row(hit.vertex), a, b), 1e-12);
      const double along = (V.row(hit.vertex).transpose() - a).dot(b - a) / (b - a).squaredNorm();
      EXPECT_NEAR(hit.along, along, 1e-12);
    }
    EXPECT_EQ(found, expected) << "trial " << trial;
    EXPECT_FALSE(expected.empty());
  }
}

// RiggedSimple's case: three rings (z = 0, 2, 4), two bones meeting at the
// middle ring, the leaf bone shorter than the mesh. Each bone takes the ring at
// its free end, the joint ring stays free for the weights to blend.
TEST(FillEmptyBones, CoarseTubeTakesTheRingsAtTheFreeEndsAndLeavesTheJointRingFree) {
  const int sides = 8;
  Mesh tube = ringTube(3, sides);
  tube.V.col(2) *= 2.0;
  const Skeleton skeleton = chain({0.0, 2.0, 3.0});
  Eigen::VectorXi H = Eigen::VectorXi::Constant(tube.V.rows(), -1);
  EXPECT_EQ(fillEmptyBones(tube.V, skeleton, H), (std::vector<int>{0, 1}));
  EXPECT_EQ(bonesVertices(H, 0), ring(0, sides));
  EXPECT_EQ(bonesVertices(H, 1), ring(2, sides));
  for (int v : ring(1, sides)) EXPECT_EQ(H(v), -1);
}

TEST(FillEmptyBones, KeepsEveryHandleAndFillsOnlyEmptyBones) {
  const int sides = 6;
  const Mesh tube = ringTube(7, sides);
  const Skeleton skeleton = chain({0.0, 2.0, 4.0, 6.0});
  Eigen::VectorXi H = Eigen::VectorXi::Constant(tube.V.rows(), -1);
  for (int v : ring(1, sides)) H(v) = 0;
  for (int v : ring(5, sides)) H(v) = 2;
  const Eigen::VectorXi before = H;
  // Bone 1 (z = 2..4, both ends joints) takes the ring at its middle, z = 3.
  EXPECT_EQ(fillEmptyBones(tube.V, skeleton, H), std::vector<int>{1});
  EXPECT_EQ(bonesVertices(H, 1), ring(3, sides));
  for (Eigen::Index v = 0; v < H.size(); ++v) {
    if (before(v) >= 0) {
      EXPECT_EQ(H(v), before(v));
    }
  }
  // Nothing left to fill: a second call changes nothing.
  const Eigen::VectorXi filled = H;
  EXPECT_TRUE(fillEmptyBones(tube.V, skeleton, H).empty());
  EXPECT_EQ(H, filled);
}

TEST(FillEmptyBones, NearJointsOnlyWhenNothingElseIsFree) {
  const int sides = 6;
  const Mesh tube = ringTube(5, sides);
  const Skeleton skeleton = chain({0.0, 2.0, 4.0});
  Eigen::VectorXi H = Eigen::VectorXi::Constant(tube.V.rows(), -1);
  // Bone 1 (z = 2..4, head a joint): its free vertices away from the joint are taken.
  for (int r : {0, 1, 3, 4})
    for (int v : ring(r, sides)) H(v) = 0;
  EXPECT_EQ(fillEmptyBones(tube.V, skeleton, H), std::vector<int>{1});
  EXPECT_EQ(bonesVertices(H, 1), ring(2, sides));  // the joint ring, the only free one
  // Every vertex a handle: the bone stays empty.
  Eigen::VectorXi full = Eigen::VectorXi::Zero(tube.V.rows());
  EXPECT_TRUE(fillEmptyBones(tube.V, skeleton, full).empty());
  EXPECT_EQ(full, Eigen::VectorXi::Zero(tube.V.rows()));
}

// Handles of two bones that touch along a line of a grid are pulled apart by
// 2 * rings + 1 edges (measured by breadth-first search here), the rest stays,
// and a bone keeps its last vertex.
TEST(SeparateHandles, TouchingHandlesEndApartAndBonesKeepAVertex) {
  const int n = 12;  // (n + 1) x (n + 1) grid vertices, columns 0..5 bone 0, 6..12 bone 1
  Eigen::MatrixXi F(2 * n * n, 3);
  for (int j = 0, f = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      F.row(f++) << a, b, d;
      F.row(f++) << a, d, c;
    }
  const int V = (n + 1) * (n + 1);
  Eigen::VectorXi H(V);
  for (int v = 0; v < V; ++v) H(v) = v % (n + 1) <= 5 ? 0 : 1;
  const auto neighbours = vertexAdjacency(F, V);
  auto gap = [&](const Eigen::VectorXi& h) {  // fewest edges between handles of different bones
    std::vector<int> distance(V, -1);
    std::vector<int> queue;
    for (int v = 0; v < V; ++v)
      if (h(v) == 0) distance[v] = 0, queue.push_back(v);
    int best = 1 << 30;
    for (std::size_t q = 0; q < queue.size(); ++q)
      for (int u : neighbours[queue[q]])
        if (distance[u] < 0) {
          distance[u] = distance[queue[q]] + 1;
          if (h(u) == 1) best = std::min(best, distance[u]);
          queue.push_back(u);
        }
    return best;
  };
  EXPECT_EQ(gap(H), 1);
  for (int rings : {1, 2, 3}) {
    Eigen::VectorXi h = H;
    const int freed = separateHandles(h, F, rings);
    EXPECT_EQ(gap(h), 2 * rings + 1) << rings << " rings";
    EXPECT_EQ(freed, 2 * rings * (n + 1)) << "one column of each bone per ring";
    for (int v = 0; v < V; ++v)
      if (h(v) >= 0) {
        EXPECT_EQ(h(v), H(v)) << "the rest keeps its bone";
      }
  }
  EXPECT_EQ(separateHandles(H, F, 0), 0);
  // A bone of two vertices next to the other bone keeps one of them.
  Eigen::VectorXi tiny = Eigen::VectorXi::Constant(V, 1);
  tiny(0) = 0;
  tiny(1) = 0;
  separateHandles(tiny, F, 2);
  EXPECT_EQ((tiny.array() == 0).count(), 1);
}
