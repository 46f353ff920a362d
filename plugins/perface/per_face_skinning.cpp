#include "per_face_skinning.h"

#include <chrono>

#include "skinning/parallel.h"

namespace skinning::plugins {

void PerFaceSkinning::bind(const BindInput& input, const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  bound_ = deformed_ = false;
  const Eigen::Index n = input.rest.vertexCount();
  SparseWeights W = bindWeights(input.weights, n, input.skeleton, 0, "perface");
  std::vector<int> fixed = rootHandleVertices(input.skeleton, input.handles, n, "perface", &fixedBone_);
  if (progress && !progress(0.1, "per-face weights")) throw Cancelled();
  blender_.bind(input.rest.F, std::move(W));
  if (progress && !progress(0.3, "factoring the Poisson system")) throw Cancelled();
  stitching_.bind(input.rest, fixed);
  centroids_.bind(stitching_.looseComponents(), blender_.weights(), input.rest.V);
  if (!stitching_.looseComponents().empty())
    warn("perface: " + std::to_string(stitching_.looseComponents().size()) +
         " mesh components contain no root-handle vertex; each is pinned by its centroid at its LBS position");
  fixedRest_.resize(static_cast<Eigen::Index>(fixed.size()), 3);
  for (std::size_t r = 0; r < fixed.size(); ++r)
    fixedRest_.row(static_cast<Eigen::Index>(r)) = input.rest.V.row(fixed[r]);
  fixedPositions_.resize(static_cast<Eigen::Index>(fixed.size()), 3);
  bound_ = true;
  bindMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (progress) progress(1.0, "bound");
}

void PerFaceSkinning::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  stretchWarning_.check(pose, "perface");
  if (!bound_) throw Error("perface: deform() called before bind()");
  if (static_cast<int>(pose.bones.size()) != blender_.weights().boneCount())
    throw Error("perface: pose has " + std::to_string(pose.bones.size()) + " bones, the weights " +
                std::to_string(blender_.weights().boneCount()));
  blender_.blend(pose.bones, faceRotations_);
  targets_.resize(faceRotations_.size());
  parallelFor(static_cast<std::int64_t>(targets_.size()), kVertexGrain, [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t f = b; f < e; ++f) targets_[f] = faceRotations_[f].toRotationMatrix();
  });
  const std::vector<int>& fixed = stitching_.fixedVertices();
  for (std::size_t r = 0; r < fixed.size(); ++r)
    fixedPositions_.row(r) =
        pose.bones[fixedBone_[r]].apply(fixedRest_.row(static_cast<Eigen::Index>(r)).transpose()).transpose();
  centroids_.evaluate(pose.bones, nullptr, looseTargets_);
  stitching_.solve(targets_, fixedPositions_, looseTargets_, X_);
  V = X_;
  deformed_ = true;
}

Statistics PerFaceSkinning::statistics() const {
  Statistics s = {{"fixed vertices", static_cast<double>(stitching_.fixedVertices().size())},
                  {"loose components pinned", static_cast<double>(stitching_.looseComponents().size())},
                  {"degenerate faces", stitching_.degenerateFaces()},
                  {"free vertices", static_cast<double>(stitching_.freeVertexCount())},
                  {"factor ms", stitching_.factorMilliseconds()},
                  {"analysis ms", stitching_.factorization().analysisMilliseconds()},
                  {"nested dissection tried", stitching_.factorization().triedNestedDissection() ? 1.0 : 0.0},
                  {"factor non-zeros", stitching_.factorNonZeros()},
                  {"bind ms", bindMs_}};
  if (deformed_) {
    s.emplace_back("stitching residual", stitching_.relativeResidual(targets_, X_));
    s.emplace_back("power iterations per face", blender_.meanIterations());
    s.emplace_back("eigen-solver fallbacks", blender_.fallbacks());
  }
  return s;
}

DeformerInfo PerFaceSkinning::info() {
  DeformerInfo info;
  info.name = "perface";
  info.description =
      "Per-face blend skinning: Markley-averaged bone rotations per face (eq. 5), Poisson-stitched (eq. 6)";
  info.capabilities.needsExamples = false;
  info.capabilities.leastSquaresFit = true;
  info.capabilities.frameStatistics = {"stitching residual", "power iterations per face", "eigen-solver fallbacks"};
  info.create = [](const ParameterSet&) { return std::make_unique<PerFaceSkinning>(); };
  return info;
}

}  // namespace skinning::plugins
