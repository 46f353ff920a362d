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
  rest_ = input.rest.V;
  degenerate_ = 0;
  bound_ = true;
  bindMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void DualQuaternionSkinning::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  stretchWarning_.check(pose, "dqs");
  if (!bound_) throw Error("dqs: deform() called before bind()");
  const int K = weights_.boneCount();
  if (static_cast<int>(pose.bones.size()) != K)
    throw Error("dqs: pose has " + std::to_string(pose.bones.size()) + " bones, the weights " + std::to_string(K));
  quaternions_.update(pose.bones, options_.hemisphereFix);  // keeps each rotation's sign; the sign table decides
  packBoneMatrices(pose.bones, matrices_);
  degenerate_ = dualQuaternionBlend(weights_, quaternions_, matrices_, rest_, V);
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
                          "vertex's dominant bone (the double-cover fix); off shows the artifact")};
  info.capabilities.needsExamples = false;
  info.create = [](const ParameterSet& p) {
    DualQuaternionOptions o;
    o.maxInfluences = static_cast<int>(p.integer("max-influences"));
    o.hemisphereFix = p.flag("hemisphere-fix");
    return std::make_unique<DualQuaternionSkinning>(o);
  };
  return info;
}

}  // namespace skinning::plugins
