#include "skinning/session.h"

#include "skinning/error.h"

namespace skinning {

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

Session::Session(const Registry& registry, Character character)
    : registry_(registry), character_(std::move(character)) {}

void Session::selectHandles(const MethodChoice& method) {
  auto selector = registry_.handleSelectors.create(method.name, method.parameters, "handle selector");
  const auto start = std::chrono::steady_clock::now();
  Eigen::VectorXi handles = selector->select(character_);
  handlesMs_ = millisecondsSince(start);
  setHandles(std::move(handles));
  selector_ = std::move(selector);
}

void Session::setHandles(Eigen::VectorXi handles) {
  const int K = character_.skeleton.boneCount();
  if (handles.size() != character_.mesh.vertexCount())
    throw Error("handles: expected " + std::to_string(character_.mesh.vertexCount()) + " entries, got " +
                std::to_string(handles.size()));
  if (handles.size() > 0 && (handles.minCoeff() < -1 || handles.maxCoeff() >= K))
    throw Error("handles: bone index outside -1.." + std::to_string(K - 1));
  handles_ = std::move(handles);
  selector_.reset();
  weights_.resize(0, 0);
  solver_.reset();
  deformer_.reset();
}

void Session::solveWeights(const MethodChoice& method, const ProgressCallback& progress) {
  if (!hasHandles()) throw Error("solve weights: select handles first");
  auto solver = registry_.weightSolvers.create(method.name, method.parameters, "weight solver");
  const auto start = std::chrono::steady_clock::now();
  Eigen::MatrixXd W = solver->solve(character_, handles_, progress);
  weightsMs_ = millisecondsSince(start);
  setWeights(std::move(W));
  solver_ = std::move(solver);
}

void Session::setWeights(Eigen::MatrixXd W) {
  if (W.rows() != character_.mesh.vertexCount() || W.cols() != character_.skeleton.boneCount())
    throw Error("weights: expected a " + std::to_string(character_.mesh.vertexCount()) + " x " +
                std::to_string(character_.skeleton.boneCount()) + " matrix, got " + std::to_string(W.rows()) +
                " x " + std::to_string(W.cols()));
  if (!W.allFinite()) throw Error("weights contain NaN or infinite values");
  if (handles_.size() == 0) handles_ = Eigen::VectorXi::Constant(W.rows(), -1);
  weights_ = std::move(W);
  solver_.reset();
  deformer_.reset();
}

void Session::bindDeformer(const MethodChoice& method, const ProgressCallback& progress) {
  if (!hasWeights()) throw Error("bind deformer: compute weights first");
  const DeformerInfo& info = registry_.deformers.get(method.name, "deformer");
  if (info.capabilities.needsExamples && character_.examples.empty())
    throw Error("deformer '" + method.name + "' needs example poses (eg*.obj / eg*.dmat in " +
                character_.directory.string() + "), and this character has none");
  auto deformer = registry_.deformers.create(method.name, method.parameters, "deformer");
  const auto start = std::chrono::steady_clock::now();
  deformer->bind({character_.mesh, character_.skeleton, weights_, handles_, character_.examples}, progress);
  bindMs_ = millisecondsSince(start);
  deformer_ = std::move(deformer);
}

Deformer& Session::deformer() {
  if (!deformer_) throw Error("no deformer bound");
  return *deformer_;
}

SkeletonPose Session::pose(const PoseParameters& parameters) const {
  return forwardKinematics(character_.skeleton, parameters);
}

void Session::deform(const PoseParameters& parameters, Eigen::MatrixXd& V) { deformer().deform(pose(parameters), V); }

}  // namespace skinning
