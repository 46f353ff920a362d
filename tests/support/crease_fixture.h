#pragma once
// Header-only test fixture of the Delta Mush deformers (plugins deltamush and
// ddm): the synthetic tube with ONE-HOT weights (each vertex rigidly on the
// bone whose segment holds it), bent by 90 degrees at its joint. LBS then
// folds the tube at the joint; smoothing deformers must remove the fold.
//
// The measures look at the middle of the tube only (rest x within one bone
// length... here 1 unit of the joint), away from the flat caps whose rims are
// 90-degree creases already at rest.
#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "deformer_fixtures.h"
#include "skinning/geometry/crease.h"
#include "skinning/metrics.h"
#include "skinning/plugin/interfaces.h"
#include "skinning/synthetic.h"

namespace skinning::test {

struct OneHotBentTube {
  explicit OneHotBentTube(double degrees = 90.0) : tube(makeTube(options())) {
    const auto& V = c().mesh.V;
    const int K = c().skeleton.boneCount();
    W = Eigen::MatrixXd::Zero(V.rows(), K);
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      W(i, std::clamp(static_cast<int>(std::floor(V(i, 0) / (kLength / K))), 0, K - 1)) = 1.0;
    bent = forwardKinematics(c().skeleton, bentTube(K, degrees));
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      if (std::abs(V(i, 0) - kLength / 2) <= 1.0) middle.push_back(static_cast<int>(i));
  }
  static TubeOptions options() {
    TubeOptions o;
    o.bones = 2;
    o.length = kLength;
    o.ringsPerBone = 24;
    o.sides = 24;
    o.radius = 0.35;
    return o;
  }
  const Character& c() const { return tube.character; }
  BindInput input() const { return {c().mesh, c().skeleton, W, tube.handles, c().examples}; }

  // Largest crease angle (degrees) in the middle of the tube.
  double maxCreaseDegrees(const Eigen::MatrixXd& V) const {
    const Eigen::VectorXd a = vertexCreaseAngles(V, c().mesh.F);
    double m = 0;
    for (int i : middle) m = std::max(m, a(i));
    return m * 180.0 / M_PI;
  }
  // Largest edge-length distortion |l/l0 - 1| in the middle of the tube.
  double maxEdgeDistortion(const Eigen::MatrixXd& V) const {
    const Eigen::VectorXd d = vertexEdgeDistortion(c().mesh.V, V, c().mesh.F);
    double m = 0;
    for (int i : middle) m = std::max(m, d(i));
    return m;
  }

  // LBS of the one-hot weights (the crease the smoothing methods must remove).
  Eigen::MatrixXd lbs() const { return denseAffineLbs(c().mesh.V, W, bent); }
  // Vertices of `middle` whose largest crease angle exceeds `degrees`.
  int creasedVertices(const Eigen::MatrixXd& V, double degrees) const {
    const Eigen::VectorXd a = vertexCreaseAngles(V, c().mesh.F);
    int count = 0;
    for (int i : middle) count += a(i) * 180.0 / M_PI > degrees;
    return count;
  }

  static constexpr double kLength = 4.0;
  SyntheticCharacter tube;
  Eigen::MatrixXd W;        // #V x 2, one-hot
  SkeletonPose bent;        // bone 1 bent by `degrees` about +z at the joint
  std::vector<int> middle;  // vertices with |x - joint| <= 1 at rest
};

// The ramp-weighted tube with loose parts added: `isolated` vertices in no
// triangle (weights: bone 0) and one separate triangle (weights: the last bone),
// far from the tube. mesh and W grow accordingly.
struct TubeWithLooseParts {
  explicit TubeWithLooseParts(int isolated = 3) : ramp() {
    mesh = ramp.c().mesh;
    const Eigen::Index n = mesh.V.rows();
    const int K = ramp.c().skeleton.boneCount();
    mesh.V.conservativeResize(n + isolated + 3, 3);
    W = Eigen::MatrixXd::Zero(n + isolated + 3, K);
    W.topRows(n) = ramp.W;
    for (int k = 0; k < isolated; ++k) {
      mesh.V.row(n + k) = Eigen::RowVector3d(0.5 + k, 1.5, 0.2);
      W(n + k, 0) = 1.0;
    }
    const Eigen::Index t = n + isolated;
    mesh.V.row(t) = Eigen::RowVector3d(3.0, -1.5, 0.0);
    mesh.V.row(t + 1) = Eigen::RowVector3d(3.3, -1.5, 0.0);
    mesh.V.row(t + 2) = Eigen::RowVector3d(3.0, -1.2, 0.1);
    W.bottomRows(3).col(K - 1).setOnes();
    mesh.F.conservativeResize(mesh.F.rows() + 1, 3);
    mesh.F.row(mesh.F.rows() - 1) =
        Eigen::RowVector3i(static_cast<int>(t), static_cast<int>(t + 1), static_cast<int>(t + 2));
    firstIsolated = static_cast<int>(n);
    isolatedCount = isolated;
  }
  BindInput input() const { return {mesh, ramp.c().skeleton, W, handles(), ramp.c().examples}; }
  const Eigen::VectorXi& handles() const {
    if (handleStore.size() == 0) {
      handleStore = Eigen::VectorXi::Constant(mesh.V.rows(), -1);
      handleStore.head(ramp.tube.handles.size()) = ramp.tube.handles;
    }
    return handleStore;
  }
  RampTube ramp;
  Mesh mesh;
  Eigen::MatrixXd W;
  int firstIsolated = 0, isolatedCount = 0;
  mutable Eigen::VectorXi handleStore;
};

}  // namespace skinning::test
