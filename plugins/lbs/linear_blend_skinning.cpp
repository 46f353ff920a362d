#include "linear_blend_skinning.h"

#include <chrono>

namespace skinning::plugins {

LinearBlendSkinning::LinearBlendSkinning(int maxInfluences, bool singlePrecision)
    : maxInfluences_(maxInfluences), singlePrecision_(singlePrecision) {
  if (maxInfluences < 0) throw Error("lbs: max-influences must be >= 0");
}

void LinearBlendSkinning::bind(const BindInput& input, const ProgressCallback&) {
  const auto start = std::chrono::steady_clock::now();
  bound_ = false;
  weights_ = bindWeights(input.weights, input.rest.vertexCount(), input.skeleton, maxInfluences_, "lbs", &report_);
  float_.bind(weights_, input.rest.V, singlePrecision_);
  if (singlePrecision_)
    rest_.resize(0, 3);  // float32 keeps the float copy only
  else
    rest_ = input.rest.V;
  bones_.assign(static_cast<std::size_t>(input.skeleton.boneCount()), PackedRow{});
  bound_ = true;
  bindMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void LinearBlendSkinning::packPose(const SkeletonPose& pose) {
  if (!bound_) throw Error("lbs: deform() called before bind()");
  if (static_cast<int>(pose.bones.size()) != weights_.boneCount())
    throw Error("lbs: pose has " + std::to_string(pose.bones.size()) + " bones, the weights " +
                std::to_string(weights_.boneCount()));
  packBoneMatrices(pose, bones_);  // the full affine transforms: LBS follows scaling joints
}

void LinearBlendSkinning::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  packPose(pose);
  if (!singlePrecision_) {
    linearBlend(weights_, bones_, rest_, V);
    return;
  }
  float_.frame.resize(weights_.vertexCount(), 3);
  linearBlend(weights_, float_.weights, bones_, float_.rest, float_.frame);
  V = float_.frame.cast<double>();
}

void LinearBlendSkinning::deformFloat(const SkeletonPose& pose, Eigen::Ref<PositionsF> V) {
  if (!singlePrecision_) {
    deform(pose, float_.frame64);
    roundPositions(float_.frame64, V, "lbs");
    return;
  }
  packPose(pose);
  linearBlend(weights_, float_.weights, bones_, float_.rest, V);
}

Statistics LinearBlendSkinning::statistics() const {
  return {{"influences per vertex", report_.averageInfluences},
          {"zero-weight vertices", report_.zeroWeightVertices},
          {"truncated vertices", report_.truncatedVertices},
          {"largest dropped weight", report_.maxDroppedWeight},
          {"bind ms", bindMs_}};
}

DeformerInfo LinearBlendSkinning::info() {
  DeformerInfo info;
  info.name = "lbs";
  info.description = "Linear blend skinning: each vertex follows the weighted sum of its bones' transforms (eq. 3)";
  info.parameters = {ParameterSpec::integer("max-influences", 0, 0, 64,
                                            "Keep only the N largest weights of each vertex (renormalized); 0 keeps "
                                            "every non-zero weight"),
                     precisionParameter()};
  info.capabilities.needsExamples = false;
  info.capabilities.exportsAsSkinnedRig = true;  // exactly what glTF viewers compute from the rig
  info.create = [](const ParameterSet& p) {
    return std::make_unique<LinearBlendSkinning>(static_cast<int>(p.integer("max-influences")), singlePrecision(p));
  };
  return info;
}

}  // namespace skinning::plugins
