#pragma once
// The pipeline every host runs, in one place: character -> handles -> weights ->
// bound deformer -> deformed frames. The CLI, the GUI and the demo all drive a
// Session, so they cannot disagree on how a method is set up.
//
//   Session s(registry, Character::load(dir));
//   s.selectHandles({"file"});                 // #V handles
//   s.solveWeights({"harmonic"});              // #V x K weights
//   s.bindDeformer({"lbs", {"max-influences=8"}});
//   s.deform(s.character().animation->sample(t, D), V);   // per frame
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "skinning/plugin/registry.h"

namespace skinning {

// A plugin name and its parameters as "key=value" strings.
struct MethodChoice {
  std::string name;
  std::vector<std::string> parameters;
};

class Session {
 public:
  Session(const Registry& registry, Character character);

  const Character& character() const { return character_; }
  const Registry& registry() const { return registry_; }

  // Each step invalidates the ones after it. Throw Error on unknown plugins or
  // parameters and on failures of the method; the session keeps its previous
  // state for the step that failed.
  void selectHandles(const MethodChoice& method);
  void setHandles(Eigen::VectorXi handles);  // e.g. loaded from a file
  void solveWeights(const MethodChoice& method, const ProgressCallback& progress = {});
  void setWeights(Eigen::MatrixXd weights);   // #V x K, e.g. from a .dmat
  void bindDeformer(const MethodChoice& method, const ProgressCallback& progress = {});

  bool hasHandles() const { return handles_.size() > 0; }
  bool hasWeights() const { return weights_.size() > 0; }
  bool hasDeformer() const { return deformer_ != nullptr; }
  const Eigen::VectorXi& handles() const { return handles_; }
  const Eigen::MatrixXd& weights() const { return weights_; }
  Deformer& deformer();
  const HandleSelector* handleSelector() const { return selector_.get(); }
  const WeightSolver* weightSolver() const { return solver_.get(); }

  // Forward kinematics, then the bound deformer. V: #V x 3.
  SkeletonPose pose(const PoseParameters& parameters) const;
  void deform(const PoseParameters& parameters, Eigen::MatrixXd& V);

  // Wall-clock milliseconds of the last selectHandles / solveWeights / bindDeformer.
  double handlesMilliseconds() const { return handlesMs_; }
  double weightsMilliseconds() const { return weightsMs_; }
  double bindMilliseconds() const { return bindMs_; }

 private:
  const Registry& registry_;
  Character character_;
  Eigen::VectorXi handles_;
  Eigen::MatrixXd weights_;
  std::unique_ptr<HandleSelector> selector_;
  std::unique_ptr<WeightSolver> solver_;
  std::unique_ptr<Deformer> deformer_;
  double handlesMs_ = 0, weightsMs_ = 0, bindMs_ = 0;
};

// Milliseconds elapsed since `start`.
double millisecondsSince(std::chrono::steady_clock::time_point start);

}  // namespace skinning
