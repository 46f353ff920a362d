#pragma once
// Header-only helpers of the deformer test suites (plugins/lbs, dqs, perface,
// context) and bench_deformers: analytic weights on the synthetic tube, rigid
// poses and small distance measures.
#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "skinning/animation.h"
#include "skinning/character.h"
#include "skinning/plugin/registry.h"
#include "skinning/rotation.h"
#include "skinning/synthetic.h"

namespace skinning::test {

// Piecewise-linear partition of unity along the tube's axis: bone k owns its
// segment, and across each joint the weight ramps linearly from one bone to the
// next over [joint - halfWidth, joint + halfWidth] (halfWidth in units of x,
// at most half a bone). #V x K, rows sum to 1, entries in [0, 1].
inline Eigen::MatrixXd tubeRampWeights(const SyntheticCharacter& tube, double halfWidth) {
  const auto& V = tube.character.mesh.V;
  const Skeleton& s = tube.character.skeleton;
  const int K = s.boneCount();
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(V.rows(), K);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const double x = V(i, 0);
    // right(j): the share of bones j+1.. at the joint between bones j and j+1.
    auto right = [&](int j) {
      if (j < 0) return 1.0;
      if (j >= K - 1) return 0.0;
      const double joint = s.tails()(j, 0);
      return std::clamp((x - joint + halfWidth) / (2.0 * halfWidth), 0.0, 1.0);
    };
    for (int k = 0; k < K; ++k) W(i, k) = right(k - 1) - right(k);
  }
  return W;
}

// Eq. (3) written out densely with the pose's affine transforms: sum_k W(i,k)
// (A_k v_i + c_k) for V #V x 3 and W #V x K; the reference LBS of format tests.
inline Eigen::MatrixXd denseAffineLbs(const Eigen::MatrixXd& V, const Eigen::MatrixXd& W, const SkeletonPose& pose) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (Eigen::Index k = 0; k < W.cols(); ++k)
      if (W(i, k) != 0) out.row(i) += W(i, k) * (pose.affine[k] * V.row(i).transpose().homogeneous()).transpose();
  return out;
}

// Eq. (3) with the pose's rigid bone transforms, written out densely:
// sum_k W(i,k) (R_k v_i + t_k). V #V x 3, W #V x K.
inline Eigen::MatrixXd denseRigidLbs(const Eigen::MatrixXd& V, const Eigen::MatrixXd& W, const SkeletonPose& pose) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (Eigen::Index k = 0; k < W.cols(); ++k)
      out.row(i) += W(i, k) * pose.bones[k].apply(V.row(i).transpose()).transpose();
  return out;
}

// The dominant bone of row i of dense weights W: the first largest weight (what
// SparseWeights puts first).
inline Eigen::Index dominantBone(const Eigen::MatrixXd& W, Eigen::Index i) {
  Eigen::Index d = 0;
  for (Eigen::Index k = 1; k < W.cols(); ++k)
    if (W(i, k) > W(i, d)) d = k;
  return d;
}

// Eq. (4), dual quaternion skinning, written out with the core DualQuaternion
// type: per vertex the weighted sum of the bones' dual quaternions, each signed
// to the hemisphere of the vertex's dominant bone (the first largest weight,
// as SparseWeights picks it), normalized, applied. The reference of the DQS-
// based deformers' suites (dqs, blend, cor).
inline Eigen::MatrixXd denseDqs(const Eigen::MatrixXd& V, const Eigen::MatrixXd& W, const SkeletonPose& pose) {
  Eigen::MatrixXd out(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Quaterniond qd = pose.bones[dominantBone(W, i)].rotation;
    DualQuaternion b;
    b.real.coeffs().setZero();
    b.dual.coeffs().setZero();
    for (Eigen::Index k = 0; k < W.cols(); ++k) {
      const DualQuaternion q = DualQuaternion::fromRigid(pose.bones[k]);
      const double s = q.real.dot(qd) < 0 ? -1.0 : 1.0;
      b.real.coeffs() += W(i, k) * s * q.real.coeffs();
      b.dual.coeffs() += W(i, k) * s * q.dual.coeffs();
    }
    out.row(i) = b.normalized().transformPoint(V.row(i).transpose()).transpose();
  }
  return out;
}

// The framework's LBS of an imported character at `seconds` of one of its clips.
inline Eigen::MatrixXd frameworkLbs(const Character& c, const PoseClip& clip, double seconds) {
  return denseAffineLbs(c.mesh.V, *c.weights, forwardKinematics(c.skeleton, clip.at(seconds)));
}

inline SkeletonPose restPose(const Skeleton& skeleton) {
  return forwardKinematics(skeleton, PoseParameters::rest(skeleton.boneCount()));
}

// Every bone moved by the same rigid transform T.
inline SkeletonPose uniformPose(int boneCount, const RigidTransform& T) {
  SkeletonPose pose;
  pose.parameters = PoseParameters::rest(boneCount);
  pose.bones.assign(static_cast<std::size_t>(boneCount), T);
  return pose;
}

inline RigidTransform someRigidMotion() {
  RigidTransform T;
  T.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  T.translation = Eigen::Vector3d(0.7, -1.3, 2.1);
  return T;
}

inline Eigen::MatrixXd applyRigid(const RigidTransform& T, const Eigen::MatrixXd& V) {
  Eigen::MatrixXd out(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) out.row(i) = T.apply(V.row(i).transpose()).transpose();
  return out;
}

// Largest distance between corresponding rows.
inline double maxRowDistance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return (A - B).rowwise().norm().maxCoeff();
}
inline double rmsRowDistance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return std::sqrt((A - B).rowwise().squaredNorm().mean());
}

// The synthetic tube with tubeRampWeights, ready to bind a deformer to.
struct RampTube {
  explicit RampTube(const TubeOptions& options = {}, double halfWidth = 0.3)
      : tube(makeTube(options)), W(tubeRampWeights(tube, halfWidth)) {}
  const Character& c() const { return tube.character; }
  BindInput input() const { return {c().mesh, c().skeleton, W, tube.handles, c().examples}; }
  SyntheticCharacter tube;
  Eigen::MatrixXd W;
};

// Largest vertex distance from the rest mesh when a bound deformer is posed at
// the rest pose.
inline double restPoseError(Deformer& deformer, const Mesh& rest, const Skeleton& skeleton) {
  Eigen::MatrixXd V;
  deformer.deform(restPose(skeleton), V);
  return maxRowDistance(V, rest.V);
}

// Largest vertex distance from the rigidly moved rest mesh when every bone of a
// bound deformer moves by someRigidMotion().
inline double rigidMotionError(Deformer& deformer, const Mesh& rest, const Skeleton& skeleton) {
  const RigidTransform T = someRigidMotion();
  Eigen::MatrixXd V;
  deformer.deform(uniformPose(skeleton.boneCount(), T), V);
  return maxRowDistance(V, applyRigid(T, rest.V));
}

// The course characters under ../shared/data that the float32 tests run on
// (those present).
inline const char* const kCourseDatasets[] = {"hand",      "cylinder", "sphere", "context-aware",
                                              "big_vegas", "doozy",    "mousey"};

// A deformer with a float kernel (lbs, dqs) at precision=float32 against the
// same at its default float64, both bound with W (#V x K) on c, at `frames`
// poses spread over c's animation (the first frame to the last).
struct PrecisionComparison {
  double errorOverDiagonal = 0;  // max_i |V32_i - V64_i| over the frames / bounding-box diagonal
  // Both 0 when the overloads agree: max |deformFloat - float(deform())| of the
  // float64 deformer (the double result rounded), and max |deform() -
  // double(deformFloat)| of the float32 one (the float result widened).
  double roundingMismatch = 0;
  double wideningMismatch = 0;
};
inline PrecisionComparison compareFloat32(const DeformerInfo& info, const Character& c, const Eigen::MatrixXd& W,
                                          const Eigen::VectorXi& handles, int frames = 5) {
  ParameterSet p64 = info.defaults(), p32 = info.defaults();
  p32.assign("precision=float32");
  auto d64 = info.create(p64), d32 = info.create(p32);
  d64->bind({c.mesh, c.skeleton, W, handles, c.examples});
  d32->bind({c.mesh, c.skeleton, W, handles, c.examples});
  const Animation& a = *c.animation;
  const Eigen::Index n = c.mesh.vertexCount();
  PrecisionComparison r;
  for (int f = 0; f < frames; ++f) {
    const double last = std::max(1.0, a.frameCount() - 1.0);  // time in reference frames
    const SkeletonPose pose = forwardKinematics(c.skeleton, a.sample(frames > 1 ? last * f / (frames - 1.0) : 0, last));
    Eigen::MatrixXd V64, V32;
    PositionsF F64(n, 3), F32(n, 3);
    d64->deform(pose, V64);
    d64->deformFloat(pose, F64);
    d32->deform(pose, V32);
    d32->deformFloat(pose, F32);
    r.errorOverDiagonal = std::max(r.errorOverDiagonal, maxRowDistance(V32, V64) / boundingBoxDiagonal(c.mesh.V));
    r.roundingMismatch =
        std::max(r.roundingMismatch, static_cast<double>((F64 - V64.cast<float>()).cwiseAbs().maxCoeff()));
    r.wideningMismatch = std::max(r.wideningMismatch, (V32 - F32.cast<double>()).cwiseAbs().maxCoeff());
  }
  return r;
}

// A tube bent at every joint about +z by `degrees` (local rotations).
inline PoseParameters bentTube(int boneCount, double degrees) {
  PoseParameters p = PoseParameters::rest(boneCount);
  for (int k = 1; k < boneCount; ++k)
    p.local[k] = Eigen::Quaterniond(Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  return p;
}

// bentTube at 35 degrees, with the root turned about (0, 1, 1), the last bone
// twisted by 1.2 rad about x and a world translation: a pose that moves every bone.
inline PoseParameters bentAndTwisted(int boneCount) {
  PoseParameters p = bentTube(boneCount, 35);
  p.local[0] = Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d(0, 1, 1).normalized()));
  p.local[boneCount - 1] =
      p.local[boneCount - 1] * Eigen::Quaterniond(Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitX()));
  p.worldTranslation << 0.5, -1.0, 2.0;
  return p;
}

}  // namespace skinning::test

#ifdef SKINNING_HAVE_HARMONIC
#include <map>
#include <mutex>

#include "harmonic_weight_solver.h"
#include "test_data.h"

namespace skinning::test {

// Harmonic weights from the reference handles of a dataset, solved once per
// process (the dataset must be present: use SKINNING_REQUIRE_DATASET first).
inline const Eigen::MatrixXd& harmonicWeights(const std::string& name) {
  static std::map<std::string, Eigen::MatrixXd> cache;
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(name);
  if (it == cache.end()) {
    plugins::HarmonicWeightSolver solver;
    it = cache.emplace(name, solver.solve(*dataset(name), referenceHandles(name))).first;
  }
  return it->second;
}

}  // namespace skinning::test
#endif
