#pragma once
// The gtest checks of precision=float32 that the lbs and dqs suites share
// (header-only, on top of deformer_fixtures.h and test_data.h).
#include <gtest/gtest.h>

#include <iostream>
#include <string>

#include "deformer_fixtures.h"
#include "skinning/error.h"
#include "test_data.h"

namespace skinning::test {

// precision=float32 against the default on every course dataset present, at 5
// frames of each animation: within 1e-6 of the bounding-box diagonal (single
// precision rounds at about 6e-8 of a coordinate), but not equal (it really is
// the float kernel); and the float overload of the default deformer is its
// double result rounded, exactly. Prints and records the error per dataset.
inline void expectFloat32NearFloat64OnCourseDatasets(const DeformerInfo& info) {
  int tested = 0;
  for (const std::string name : kCourseDatasets) {
    const Character* c = dataset(name);
    if (!c) continue;
    const Eigen::VectorXi& handles = referenceHandles(name);
    const PrecisionComparison r = compareFloat32(info, *c, solverWeights(*c, handles), handles);
    ::testing::Test::RecordProperty(name + "_float32_error_over_diagonal", std::to_string(r.errorOverDiagonal));
    std::cout << info.name << " float32 " << name << ": max |V32 - V64| / diagonal = " << r.errorOverDiagonal << '\n';
    EXPECT_LE(r.errorOverDiagonal, 1e-6) << name;
    EXPECT_GT(r.errorOverDiagonal, 0.0) << name << ": float32 must run the float kernel";
    EXPECT_EQ(r.roundingMismatch, 0.0) << name << ": deformFloat at float64 is deform() rounded";
    EXPECT_EQ(r.wideningMismatch, 0.0) << name << ": deform() at float32 is deformFloat widened";
    ++tested;
  }
  if (tested == 0) GTEST_SKIP() << "no course dataset in " << sharedDataDir();
}

// The float kernel on the ramp tube against `reference` (the written-out
// equation in double: #V x 3 from the rest positions, W and the pose), to 4e-7
// of the largest coordinate; and its checks: deformFloat before bind is an
// Error, and a buffer of the wrong size is refused and left as it was.
template <class Reference>
void expectFloat32FollowsReference(const DeformerInfo& info, const Reference& reference) {
  RampTube t;
  ParameterSet p = info.defaults();
  p.assign("precision=float32");
  auto d = info.create(p);
  const Eigen::Index n = t.c().mesh.vertexCount();
  PositionsF V(n, 3);
  EXPECT_THROW(d->deformFloat(restPose(t.c().skeleton), V), Error);  // before bind
  d->bind(t.input());
  PoseParameters pose = t.c().animation->frame(t.c().animation->frameCount() - 1);
  pose.worldTranslation = Eigen::Vector3d(0.2, 0.1, -0.4);
  const SkeletonPose posed = forwardKinematics(t.c().skeleton, pose);
  d->deformFloat(posed, V);
  const Eigen::MatrixXd expected = reference(t.c().mesh.V, t.W, posed);
  EXPECT_LE(maxRowDistance(V.cast<double>(), expected), 4e-7 * expected.cwiseAbs().maxCoeff());
  PositionsF wrong = PositionsF::Constant(n - 1, 3, 7.0f);
  EXPECT_THROW(d->deformFloat(posed, wrong), Error);
  EXPECT_TRUE((wrong.array() == 7.0f).all()) << "a refused buffer is left as it was";
}

}  // namespace skinning::test
