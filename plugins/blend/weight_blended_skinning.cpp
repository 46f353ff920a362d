#include "weight_blended_skinning.h"

#include <chrono>
#include <cmath>

#include "skinning/io/dmat.h"
#include "skinning/parallel.h"

namespace skinning::plugins {

WeightBlendedSkinning::WeightBlendedSkinning(WeightBlendedOptions options) : options_(std::move(options)) {
  if (!(options_.blend >= 0.0 && options_.blend <= 1.0))
    throw Error("blend: blend must be in [0, 1], got " + std::to_string(options_.blend));
}

void WeightBlendedSkinning::bind(const BindInput& input, const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  if (progress && !progress(0.0, "blend weights")) throw Cancelled();
  bound_ = false;
  const Eigen::Index n = input.rest.vertexCount();
  SparseWeights W = bindWeights(input.weights, n, input.skeleton, 0, "blend", &report_);
  Eigen::VectorXd b;
  if (options_.blendMap.empty()) {
    b = Eigen::VectorXd::Constant(n, options_.blend);
  } else {
    const std::string& file = options_.blendMap;
    Eigen::MatrixXd M;
    try {
      M = io::readDmat(file);  // FileError naming the file: missing, unreadable, NaN/Inf, malformed
    } catch (const FileError& e) {
      // Keep the reader's message, without its "FILE:LINE: " prefix (FileError adds it again).
      std::string message = e.what();
      const std::string prefix = e.file() + ":" + (e.line() > 0 ? std::to_string(e.line()) + ":" : "") + " ";
      if (message.rfind(prefix, 0) == 0) message.erase(0, prefix.size());
      throw FileError(e.file(), e.line(), "blend: blend map: " + message);
    }
    if (M.rows() != n || M.cols() != 1)
      throw FileError(file, 0,
                      "blend: blend map is " + std::to_string(M.rows()) + " x " + std::to_string(M.cols()) +
                          ", expected #V x 1 = " + std::to_string(n) + " x 1");
    for (Eigen::Index i = 0; i < n; ++i)
      if (!(M(i, 0) >= 0.0 && M(i, 0) <= 1.0))  // also NaN
        throw FileError(file, 0,
                        "blend: blend map value " + std::to_string(M(i, 0)) + " of vertex " + std::to_string(i) +
                            " is outside [0, 1]");
    b = M.col(0);
  }
  weights_ = std::move(W);
  b_ = std::move(b);
  anyDqs_ = n > 0 && b_.maxCoeff() > 0.0;
  rest_ = input.rest.V;
  degenerate_ = 0;
  if (progress && !progress(1.0, "blend weights")) throw Cancelled();
  bound_ = true;
  bindMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void WeightBlendedSkinning::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  if (!bound_) throw Error("blend: deform() called before bind()");
  const int K = weights_.boneCount();
  if (static_cast<int>(pose.bones.size()) != K)
    throw Error("blend: pose has " + std::to_string(pose.bones.size()) + " bones, the weights " + std::to_string(K));
  packBoneMatrices(pose, affine_);  // LBS follows stretching joints, as `lbs`
  linearBlend(weights_, affine_, rest_, lbs_);
  if (!anyDqs_) {  // b = 0 everywhere: plain LBS
    V = lbs_;
    degenerate_ = 0;
    return;
  }
  stretchWarning_.check(pose, "blend");
  quaternions_.update(pose.bones);
  packBoneMatrices(pose.bones, rigid_);
  degenerate_ = dualQuaternionBlend(weights_, quaternions_, rigid_, rest_, dqs_);
  const Eigen::Index n = rest_.rows();
  V.resize(n, 3);
  parallelFor(n, kVertexGrain, [&](std::int64_t begin, std::int64_t end) {
    const auto b = b_.segment(begin, end - begin).array();
    for (int c = 0; c < 3; ++c)
      V.col(c).segment(begin, end - begin).array() = (1.0 - b) * lbs_.col(c).segment(begin, end - begin).array() +
                                                     b * dqs_.col(c).segment(begin, end - begin).array();
  });
}

Statistics WeightBlendedSkinning::statistics() const {
  const double n = static_cast<double>(b_.size());
  return {{"mean blend", n > 0 ? b_.mean() : 0.0},
          {"vertices with b = 0", static_cast<double>((b_.array() == 0.0).count())},
          {"vertices with b = 1", static_cast<double>((b_.array() == 1.0).count())},
          {"influences per vertex", report_.averageInfluences},
          {"zero-weight vertices", report_.zeroWeightVertices},
          {"degenerate blends", degenerate_},
          {"bind ms", bindMs_}};
}

DeformerInfo WeightBlendedSkinning::info() {
  DeformerInfo info;
  info.name = "blend";
  info.description = "Weight-blended skinning: per vertex (1 - b) LBS + b DQS, b from a map or one value";
  info.parameters = {
      ParameterSpec::number("blend", 0.5, 0.0, 1.0, "b of every vertex when no blend map is given: 0 = LBS, 1 = DQS"),
      ParameterSpec::filePath("blend-map", "",
                              "Per-vertex b: a .dmat of #V x 1 values in [0, 1]; empty: `blend` everywhere")};
  info.capabilities.needsExamples = false;
  info.create = [](const ParameterSet& p) {
    WeightBlendedOptions o;
    o.blend = p.number("blend");
    o.blendMap = p.text("blend-map");
    return std::make_unique<WeightBlendedSkinning>(o);
  };
  return info;
}

}  // namespace skinning::plugins
