#pragma once
// Header-only fixtures of the weight solver suites (plugins/harmonic,
// biharmonic, bbw, heat): the contract check and a flat strip with an analytic answer.
//
// makeStrip: the rectangle [-a, 1 + a] x [0, height] in the z = 0 plane, as a
// grid of (columns + 1) x (rows + 1) vertices split into right triangles, with
// two bones along x (bone 0 over x < 0.5, bone 1 over x > 0.5). Handles: bone 0
// on x <= 0, bone 1 on x >= 1. A k-harmonic weight that depends on x only
// solves the 1D problem w^(2k) = 0 on [0, 1] with w = 1, 0 at the ends and,
// because the handles cover strips, vanishing derivatives up to order k - 1
// there: k = 1 gives 1 - t, k = 2 the cubic smoothstep 1 - 3t^2 + 2t^3,
// k = 3 the quintic 1 - 10t^3 + 15t^4 - 6t^5 (with t = x).
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "skinning/character.h"
#include "skinning/synthetic.h"

namespace skinning::test {

struct Strip {
  Character character;
  Eigen::VectorXi handles;  // #V: 0, 1 or -1
  double spacing = 0;       // grid step along x
};

inline Strip makeStrip(int columnsPerUnit = 50, double margin = 0.2, double height = 0.2) {
  const int columns = static_cast<int>(std::lround((1.0 + 2.0 * margin) * columnsPerUnit));
  const double h = (1.0 + 2.0 * margin) / columns;
  const int rows = std::max(2, static_cast<int>(std::lround(height / h)));
  const double hy = height / rows;
  Strip s;
  s.spacing = h;
  Mesh& m = s.character.mesh;
  m.V.resize((columns + 1) * (rows + 1), 3);
  s.handles.resize(m.V.rows());
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i <= columns; ++i) {
      const int v = j * (columns + 1) + i;
      const double x = -margin + i * h;
      m.V.row(v) << x, j * hy, 0.0;
      s.handles(v) = x <= 1e-9 ? 0 : (x >= 1.0 - 1e-9 ? 1 : -1);
    }
  m.F.resize(2 * columns * rows, 3);
  int f = 0;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < columns; ++i) {
      const int a = j * (columns + 1) + i, b = a + 1, c = a + columns + 1, d = c + 1;
      m.F.row(f++) << a, b, d;
      m.F.row(f++) << a, d, c;
    }
  Eigen::MatrixXd heads(2, 3), tails(2, 3);
  heads << -margin, height / 2, 0, 0.5, height / 2, 0;
  tails << 0.5, height / 2, 0, 1.0 + margin, height / 2, 0;
  Eigen::MatrixXi edges(1, 2);
  edges << 0, 1;
  s.character.skeleton = Skeleton(heads, tails, edges);
  return s;
}

// A capped cylinder (core's makeTube: radius 0.3 around the x axis, x from 0
// to 4, flat fanned caps) with two collinear bones on the axis that do not
// touch: bone 0 from x = 0.4 to 1.4, bone 1 from 2.6 to 3.6. No handle
// vertices (all -1): in the volume the bones alone constrain the weights.
// Between the bones the cross-section is constant and both bones are far, so
// the harmonic weight of bone 0 there is, up to the meshing, the 1D solution:
// linear in x, 1/2 at x = 2 by symmetry.
struct CappedCylinder {
  Character character;
  Eigen::VectorXi handles;                                 // all -1
  static constexpr double boneEnd = 1.4, boneStart = 2.6;  // where bone 0 ends and bone 1 starts
};

inline CappedCylinder makeCappedCylinder(int ringsPerBone = 12, int sides = 16) {
  TubeOptions options;
  options.bones = 2;
  options.ringsPerBone = ringsPerBone;
  options.sides = sides;
  options.radius = 0.3;
  options.length = 4.0;
  CappedCylinder c;
  c.character = makeTube(options).character;
  Eigen::MatrixXd heads(2, 3), tails(2, 3);
  heads << 0.4, 0, 0, CappedCylinder::boneStart, 0, 0;
  tails << CappedCylinder::boneEnd, 0, 0, 3.6, 0, 0;
  Eigen::MatrixXi edges(1, 2);
  edges << 0, 1;
  c.character.skeleton = Skeleton(heads, tails, edges);
  c.handles = Eigen::VectorXi::Constant(c.character.mesh.vertexCount(), -1);
  return c;
}

// The WeightSolver contract: W #V x K, finite, in [0, 1], rows summing to 1 (to
// 1e-12), exactly one-hot on handle vertices (handles #V, bone or -1).
inline void expectValidWeights(const Eigen::MatrixXd& W, const Eigen::VectorXi& handles, int boneCount) {
  ASSERT_EQ(W.rows(), handles.size());
  ASSERT_EQ(W.cols(), boneCount);
  ASSERT_TRUE(W.allFinite());
  EXPECT_GE(W.minCoeff(), 0.0);
  EXPECT_LE(W.maxCoeff(), 1.0);
  EXPECT_LT((W.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
  int wrongHandleRows = 0;
  for (Eigen::Index v = 0; v < handles.size(); ++v) {
    if (handles(v) < 0) continue;
    Eigen::RowVectorXd expected = Eigen::RowVectorXd::Zero(boneCount);
    expected(handles(v)) = 1.0;
    if (W.row(v) != expected) ++wrongHandleRows;  // exact: 1 and 0, no rounding
  }
  EXPECT_EQ(wrongHandleRows, 0);
}

// The value of the named entry of a solver's statistics() (a test failure and
// 0 when there is none).
inline double statistic(const std::vector<std::pair<std::string, double>>& statistics, const std::string& name) {
  for (const auto& [key, value] : statistics)
    if (key == name) return value;
  ADD_FAILURE() << "no statistic " << name;
  return 0;
}

// The analytic k-harmonic weight of bone 0 at t in [0, 1] (see above).
inline double stripWeight(int order, double t) {
  if (order == 1) return 1.0 - t;
  if (order == 2) return 1.0 - 3 * t * t + 2 * t * t * t;
  return 1.0 - 10 * t * t * t + 15 * t * t * t * t - 6 * t * t * t * t * t;
}

}  // namespace skinning::test
