// The vector helpers of the per-frame kernels (geometry/simd.h) against plain
// scalar loops written here: unaligned loads and stores of v4d / v8d, a kernel
// compiled with SKINNING_SIMD_CLONES (whichever clone this CPU gets), and
// core's vectorized kernels built on them (linearBlend, dualQuaternionBlend)
// against eq. 3 and eq. 4 written out densely (deformer_fixtures.h).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "deformer_fixtures.h"
#include "skinning/geometry/quaternion_blend.h"
#include "skinning/geometry/simd.h"
#include "skinning/geometry/sparse_weights.h"

using namespace skinning;

namespace {

// y[i] = a * x[i] + y[i] in blocks of 8 and 4 with the header's macros, the
// rest one by one: the shape of core's kernels.
SKINNING_SIMD_CLONES
void axpyKernel(int n, double a, const double* x, double* y) {
  int i = 0;
  for (; i + 8 <= n; i += 8) SKINNING_STORE8(y + i, a * SKINNING_LOAD8(x + i) + SKINNING_LOAD8(y + i));
  for (; i + 4 <= n; i += 4) SKINNING_STORE4(y + i, a * SKINNING_LOAD4(x + i) + SKINNING_LOAD4(y + i));
  for (; i < n; ++i) y[i] = a * x[i] + y[i];
}

// Sum of x[i] * x[i] with 8 lanes, reduced at the end.
SKINNING_SIMD_CLONES
double sumOfSquaresKernel(int n, const double* x) {
  simd::v8d s = {0, 0, 0, 0, 0, 0, 0, 0};
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    const simd::v8d v = SKINNING_LOAD8(x + i);
    s += v * v;
  }
  double total = 0;
  for (int lane = 0; lane < 8; ++lane) total += s[lane];
  for (; i < n; ++i) total += x[i] * x[i];
  return total;
}

std::vector<double> randomValues(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<double> v(n);
  for (double& x : v) x = u(rng);
  return v;
}

}  // namespace

TEST(Simd, UnalignedLoadsAndStoresMoveTheRightDoubles) {
  // Offsets 0..7 doubles into a buffer: every alignment a kernel can meet.
  std::vector<double> buffer(32);
  for (std::size_t i = 0; i < buffer.size(); ++i) buffer[i] = 1.0 + static_cast<double>(i);
  for (int offset = 0; offset < 8; ++offset) {
    const double* p = buffer.data() + offset;
    const simd::v4d four = SKINNING_LOAD4(p);
    const simd::v8d eight = SKINNING_LOAD8(p);
    for (int lane = 0; lane < 4; ++lane) EXPECT_EQ(four[lane], p[lane]) << "offset " << offset;
    for (int lane = 0; lane < 8; ++lane) EXPECT_EQ(eight[lane], p[lane]) << "offset " << offset;
    std::vector<double> out(20, -1.0);
    SKINNING_STORE4(out.data() + offset, four * 2.0);
    SKINNING_STORE8(out.data() + offset + 4, eight - 1.0);
    for (int k = 0; k < 20; ++k) {
      double expected = -1.0;
      if (k >= offset && k < offset + 4) expected = 2.0 * p[k - offset];
      if (k >= offset + 4 && k < offset + 12) expected = p[k - offset - 4] - 1.0;
      EXPECT_EQ(out[static_cast<std::size_t>(k)], expected) << "offset " << offset << ", element " << k;
    }
  }
}

TEST(Simd, ClonedKernelsAgreeWithTheScalarLoop) {
  const std::vector<double> x = randomValues(64, 1), y0 = randomValues(64, 2);
  for (int n = 0; n <= 37; ++n)
    for (int offset = 0; offset < 3; ++offset) {
      std::vector<double> y = y0, expected = y0;
      axpyKernel(n, -1.75, x.data() + offset, y.data() + offset);
      for (int i = 0; i < n; ++i)
        expected[static_cast<std::size_t>(offset + i)] += -1.75 * x[static_cast<std::size_t>(offset + i)];
      for (std::size_t i = 0; i < y.size(); ++i) {
        // A fused multiply-add in a vector clone differs from the scalar loop by at most one rounding.
        EXPECT_NEAR(y[i], expected[i], 4e-16 * (std::abs(expected[i]) + 1.75 * std::abs(x[i])))
            << "n " << n << ", offset " << offset << ", element " << i;
        if (static_cast<int>(i) < offset || static_cast<int>(i) >= offset + n) {
          EXPECT_EQ(y[i], y0[i]) << "untouched";
        }
      }
      double reference = 0;
      for (int i = 0; i < n; ++i)
        reference += x[static_cast<std::size_t>(offset + i)] * x[static_cast<std::size_t>(offset + i)];
      EXPECT_NEAR(sumOfSquaresKernel(n, x.data() + offset), reference, 1e-13 * (reference + 1)) << "n " << n;
    }
  // Small integers: every operation is exact, so any clone gives the same bits.
  std::vector<double> small(29), out(29, 1.0);
  for (std::size_t i = 0; i < small.size(); ++i) small[i] = static_cast<double>(static_cast<int>(i) - 14);
  axpyKernel(29, 3.0, small.data(), out.data());
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i], 3.0 * small[i] + 1.0);
  EXPECT_EQ(sumOfSquaresKernel(29, small.data()), 2.0 * (14 * 15 * 29) / 6.0);  // 2 * sum k^2, k = 1..14
}

// Core's kernels that use the vector types, on more vertices than a block (64)
// and with up to every bone influencing a vertex.
TEST(Simd, CoreBlendKernelsAgreeWithTheScalarEquations) {
  TubeOptions o;
  o.bones = 5;
  o.ringsPerBone = 9;
  const skinning::test::RampTube t(o, 0.35);  // bones of length 0.8: ramps of at most half a bone
  const Character& c = t.c();
  const int K = c.skeleton.boneCount();
  // Ramp weights (1 or 2 influences) and dense ones (every bone).
  Eigen::MatrixXd dense = 0.7 * t.W;
  dense.array() += 0.3 / K;
  PoseParameters p = skinning::test::bentTube(K, 35);
  p.local[0] = Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, -2, 0.5).normalized()));
  p.local[2] = Eigen::Quaterniond(Eigen::AngleAxisd(2.4, Eigen::Vector3d::UnitX())) * p.local[2];
  p.worldTranslation << 0.3, -1.2, 0.7;
  const SkeletonPose pose = forwardKinematics(c.skeleton, p);
  BoneMatrices packed;
  packBoneMatrices(pose.bones, packed);
  BoneQuaternions quaternions;
  quaternions.update(pose.bones);
  const std::vector<const Eigen::MatrixXd*> weights = {&t.W, &dense};
  for (const Eigen::MatrixXd* W : weights) {
    const SparseWeights sparse = SparseWeights::fromDense(*W);
    Eigen::MatrixXd lbs, dqs;
    linearBlend(sparse, packed, c.mesh.V, lbs);
    EXPECT_LT(skinning::test::maxRowDistance(lbs, skinning::test::denseRigidLbs(c.mesh.V, *W, pose)), 1e-13);
    EXPECT_EQ(dualQuaternionBlend(sparse, quaternions, packed, c.mesh.V, dqs), 0) << "no degenerate blend";
    EXPECT_LT(skinning::test::maxRowDistance(dqs, skinning::test::denseDqs(c.mesh.V, *W, pose)), 1e-12);
  }
}
