#include "dual_quaternion_skinning.h"

#include <chrono>
#include <cmath>

namespace skinning::plugins {

DualQuaternionSkinning::DualQuaternionSkinning(DualQuaternionOptions options) : options_(options) {
  if (options.maxInfluences < 0) throw Error("dqs: max-influences must be >= 0");
}

void DualQuaternionSkinning::bind(const BindInput& input, const ProgressCallback&) {
  const auto start = std::chrono::steady_clock::now();
  bound_ = false;
  weights_ =
      bindWeights(input.weights, input.rest.vertexCount(), input.skeleton, options_.maxInfluences, "dqs", &report_);
  float_.bind(weights_, input.rest.V, options_.singlePrecision);
  if (options_.singlePrecision)
    rest_.resize(0, 3);  // float32 keeps the float copy only
  else
    rest_ = input.rest.V;
  degenerate_ = 0;
  bound_ = true;
  bindMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void DualQuaternionSkinning::packPose(const SkeletonPose& pose) {
  stretchWarning_.check(pose, "dqs");
  if (!bound_) throw Error("dqs: deform() called before bind()");
  const int K = weights_.boneCount();
  if (static_cast<int>(pose.bones.size()) != K)
    throw Error("dqs: pose has " + std::to_string(pose.bones.size()) + " bones, the weights " + std::to_string(K));
  quaternions_.update(pose.bones, options_.hemisphereFix);  // keeps each rotation's sign; the sign table decides
  packBoneMatrices(pose.bones, matrices_);
}

void DualQuaternionSkinning::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  packPose(pose);
  if (!options_.singlePrecision) {
    degenerate_ = dualQuaternionBlend(weights_, quaternions_, matrices_, rest_, V);
    return;
  }
  float_.frame.resize(weights_.vertexCount(), 3);
  degenerate_ = dualQuaternionBlend(weights_, float_.weights, quaternions_, matrices_, float_.rest, float_.frame);
  V = float_.frame.cast<double>();
}

void DualQuaternionSkinning::deformFloat(const SkeletonPose& pose, Eigen::Ref<PositionsF> V) {
  if (!options_.singlePrecision) {
    deform(pose, float_.frame64);
    roundPositions(float_.frame64, V, "dqs");
    return;
  }
  packPose(pose);
  degenerate_ = dualQuaternionBlend(weights_, float_.weights, quaternions_, matrices_, float_.rest, V);
}

Statistics DualQuaternionSkinning::statistics() const {
  return {{"influences per vertex", report_.averageInfluences},
          {"zero-weight vertices", report_.zeroWeightVertices},
          {"degenerate blends", degenerate_},
          {"bind ms", bindMs_}};
}

DeformerInfo DualQuaternionSkinning::info() {
  DeformerInfo info;
  info.name = "dqs";
  info.description = "Dual quaternion skinning: normalized blend of the bones' unit dual quaternions (eq. 4)";
  info.parameters = {
      ParameterSpec::integer("max-influences", 0, 0, 64,
                             "Keep only the N largest weights of each vertex (renormalized); 0 keeps every non-zero "
                             "weight"),
      ParameterSpec::flag("hemisphere-fix", true,
                          "Negate a bone's dual quaternion whose rotation lies on the other hemisphere than the "
                          "vertex's dominant bone (the double-cover fix); off shows the artifact"),
      precisionParameter()};
  info.capabilities.needsExamples = false;
  info.create = [](const ParameterSet& p) {
    DualQuaternionOptions o;
    o.maxInfluences = static_cast<int>(p.integer("max-influences"));
    o.hemisphereFix = p.flag("hemisphere-fix");
    o.singlePrecision = singlePrecision(p);
    return std::make_unique<DualQuaternionSkinning>(o);
  };
  return info;
}

}  // namespace skinning::plugins
