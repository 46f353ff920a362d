// Core's Poisson stitching (geometry/poisson_stitching.h), moved from the
// perface suite: a shape rebuilt from its own deformation gradients, the
// residual of incompatible targets, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "deformer_fixtures.h"
#include "skinning/geometry/poisson_stitching.h"
#include "skinning/synthetic.h"

using namespace skinning;
using namespace skinning::test;

namespace {

using Tube = RampTube;

}  // namespace

TEST(PoissonStitching, ReproducesAShapeFromItsOwnGradients) {
  Tube t;
  const Mesh& rest = t.c().mesh;
  // A smooth non-rigid deformation: bend, taper and shear.
  Eigen::MatrixXd U(rest.vertexCount(), 3);
  for (Eigen::Index i = 0; i < rest.vertexCount(); ++i) {
    const double x = rest.V(i, 0), y = rest.V(i, 1), z = rest.V(i, 2);
    const double a = 0.3 * x, s = 1.0 + 0.1 * x;
    U.row(i) << (x + 0.5 * y) * std::cos(a) - s * y * std::sin(a), (x + 0.5 * y) * std::sin(a) + s * y * std::cos(a),
        s * z + 0.05 * x * x;
  }
  std::vector<int> fixed;
  for (Eigen::Index i = 0; i < rest.vertexCount(); ++i)
    if (t.tube.handles(i) == 0) fixed.push_back(static_cast<int>(i));
  PoissonStitching stitching;
  stitching.bind(rest, fixed);
  EXPECT_TRUE(stitching.looseComponents().empty());
  std::vector<Eigen::Matrix3d> D;
  faceDeformationGradients(rest, U, D);
  Eigen::MatrixXd fixedPositions(fixed.size(), 3);
  for (std::size_t r = 0; r < fixed.size(); ++r) fixedPositions.row(r) = U.row(fixed[r]);
  Eigen::MatrixXd X;
  stitching.solve(D, fixedPositions, Eigen::MatrixXd(0, 3), X);
  EXPECT_LT(maxRowDistance(X, U), 1e-10);
  EXPECT_LT(stitching.relativeResidual(D, X), 1e-10);
  // Incompatible targets (a rotation field that is not a gradient) leave a residual.
  std::vector<Eigen::Matrix3d> R(D.size());
  for (Eigen::Index f = 0; f < rest.faceCount(); ++f)
    R[f] = Eigen::AngleAxisd(0.5 * rest.V(rest.F(f, 0), 1), Eigen::Vector3d::UnitX()).toRotationMatrix();
  stitching.solve(R, fixedPositions, Eigen::MatrixXd(0, 3), X);
  EXPECT_GT(stitching.relativeResidual(R, X), 1e-3);
}

TEST(PoissonStitching, RejectsBadInput) {
  Tube t;
  PoissonStitching stitching;
  EXPECT_THROW(stitching.bind(t.c().mesh, {0, 0}), Error);
  EXPECT_THROW(stitching.bind(t.c().mesh, {static_cast<int>(t.c().mesh.vertexCount())}), Error);
  stitching.bind(t.c().mesh, {0, 1, 2});
  Eigen::MatrixXd X;
  std::vector<Eigen::Matrix3d> targets(3, Eigen::Matrix3d::Identity());
  EXPECT_THROW(stitching.solve(targets, Eigen::MatrixXd::Zero(3, 3), Eigen::MatrixXd(0, 3), X), Error);
}
