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
#include <filesystem>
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
  // Whatever a plugin throws reaches the caller as a skinning::Error (type in
  // core) naming the plugin; std::bad_alloc says what was being computed and for
  // how large a mesh.
  void selectHandles(const MethodChoice& method);
  void setHandles(Eigen::VectorXi handles);  // e.g. loaded from a file
  // A solver that uses the character's own weights (Capabilities::
  // usesCharacterWeights) needs no handles; others need selectHandles first.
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

  // Forward kinematics, then the bound deformer. V: #V x 3. The deformer's output
  // is checked: a wrong shape or a NaN/infinite coordinate is an Error naming the
  // plugin (the check is one pass over V, cheap next to any deformer).
  SkeletonPose pose(const PoseParameters& parameters) const;
  void deform(const PoseParameters& parameters, Eigen::MatrixXd& V);
  void deform(const SkeletonPose& pose, Eigen::MatrixXd& V);
  const std::string& deformerName() const { return deformerName_; }
  // The bound deformer's unposed examples (see Deformer), checked like deform().
  std::vector<Eigen::MatrixXd> unposedExamples();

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
  std::string deformerName_;
  double handlesMs_ = 0, weightsMs_ = 0, bindMs_ = 0;
};

// Opens a character the way every host does: a course-format folder
// (Character::load), or a file read by the character reader plugin registered
// for its extension (case-insensitive; where several readers take it, the most
// specialised, i.e. the one with the fewest extensions, wins; `reader` names one
// explicitly). `animation` chooses what Character::animation plays for files
// with clips: "all" (every clip together on one timeline, the default, as the
// Khronos sample viewer does), a clip index "0", "1", ..., or a clip name.
// Throws Error for an unknown extension (naming the known ones) or clip.
Character loadCharacter(const Registry& registry, const std::filesystem::path& path,
                        const std::string& animation = "all", const std::string& reader = "");

// The character writer plugin registered for the extension of `path` (as for
// readers, the most specialised wins). Throws Error naming the known extensions.
const CharacterWriterInfo& writerFor(const Registry& registry, const std::filesystem::path& path);

// The handle selector hosts use when the user names none: the reference handles
// of a dataset folder that has a handles.dmat ("file"), else "cylinder".
std::string defaultHandleSelector(const Character& character);

// The project's default character (data/default): installed under
// <prefix>/share/skinning/data/default (found from libskinning_core.so's folder),
// else the source tree's data/default. Throws Error naming the places looked at.
std::filesystem::path defaultCharacterPath();

// Milliseconds elapsed since `start`.
double millisecondsSince(std::chrono::steady_clock::time_point start);

}  // namespace skinning
