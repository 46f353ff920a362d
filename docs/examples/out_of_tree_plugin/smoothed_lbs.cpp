#include "smoothed_lbs.h"

#include <chrono>
#include <vector>

#include "skinning/error.h"
#include "skinning/geometry/laplacian.h"

namespace example {

void SmoothedLbs::bind(const skinning::BindInput& input, const skinning::ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Index n = input.rest.vertexCount();
  if (input.weights.rows() != n || input.weights.cols() != input.skeleton.boneCount())
    throw skinning::Error("smoothed_lbs: the weights must be #V x K");
  const auto neighbours = skinning::vertexAdjacency(input.rest.F, n);
  rest_ = input.rest.V;
  weights_ = input.weights;
  Eigen::MatrixXd next(weights_.rows(), weights_.cols());
  for (int step = 0; step < iterations_; ++step) {
    if (progress && !progress(double(step) / iterations_, "smoothing weights")) throw skinning::Cancelled();
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& around = neighbours[static_cast<std::size_t>(i)];
      if (around.empty() || (input.handles.size() == n && input.handles(i) >= 0)) {
        next.row(i) = weights_.row(i);
        continue;
      }
      Eigen::RowVectorXd mean = Eigen::RowVectorXd::Zero(weights_.cols());
      for (int j : around) mean += weights_.row(j);
      next.row(i) = (1.0 - strength_) * weights_.row(i) + strength_ * mean / double(around.size());
    }
    weights_.swap(next);
  }
  bindMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void SmoothedLbs::deform(const skinning::SkeletonPose& pose, Eigen::MatrixXd& V) {
  const Eigen::Index n = rest_.rows(), K = weights_.cols();
  if (static_cast<Eigen::Index>(pose.bones.size()) != K)
    throw skinning::Error("smoothed_lbs: the pose has the wrong bone count");
  // The full affine transforms [A | c] when the pose has them (forwardKinematics
  // always does), else the rigid ones.
  std::vector<Eigen::Matrix<double, 3, 4>> X(static_cast<std::size_t>(K));
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto b = static_cast<std::size_t>(k);
    if (pose.affine.size() == pose.bones.size())
      X[b] = pose.affine[b];
    else
      X[b] << pose.bones[b].rotation.toRotationMatrix(), pose.bones[b].translation;
  }
  V.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector4d x = rest_.row(i).transpose().homogeneous();
    Eigen::Vector3d y = Eigen::Vector3d::Zero();
    for (Eigen::Index k = 0; k < K; ++k)
      if (const double w = weights_(i, k); w != 0.0) y += w * (X[static_cast<std::size_t>(k)] * x);
    V.row(i) = y.transpose();
  }
}

skinning::Statistics SmoothedLbs::statistics() const {
  const double unity = weights_.size() ? (weights_.rowwise().sum().array() - 1.0).abs().maxCoeff() : 0.0;
  return {{"partition of unity error", unity}, {"bind ms", bindMs_}};
}

skinning::DeformerInfo SmoothedLbs::info() {
  skinning::DeformerInfo info;
  info.name = "smoothed_lbs";
  info.description = "Linear blend skinning with weights smoothed over the mesh at bind (example plugin)";
  info.parameters = {
      skinning::ParameterSpec::integer("iterations", 5, 0, 100, "Smoothing steps at bind (0: plain LBS)"),
      skinning::ParameterSpec::number("strength", 0.5, 0.0, 1.0,
                                      "How far each step moves a weight towards its neighbours' mean")};
  info.create = [](const skinning::ParameterSet& p) {
    return std::make_unique<SmoothedLbs>(static_cast<int>(p.integer("iterations")), p.number("strength"));
  };
  return info;
}

}  // namespace example
