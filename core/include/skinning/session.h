#pragma once
// One pipeline: character -> handles -> weights -> bound deformer -> deformed
// frames. Hosts make their sessions through a Workbench (workbench.h), which
// shares the character, the defaults and the cached handles and weights between
// them; a Session of its own is for a single run (tests, scripts).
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

// A plugin name and its parameters as "key=value" strings. An empty name asks
// for the default method of that step (defaultSetup in workbench.h).
struct MethodChoice {
  std::string name;
  std::vector<std::string> parameters;
};

// What one step computed, with how: shared (not copied) between the sessions of
// one Workbench. `method` is empty for values a host set itself.
template <class T>
struct StepResult {
  std::shared_ptr<const T> value;
  MethodChoice method;
  Statistics statistics;    // the plugin's statistics() right after the step
  double milliseconds = 0;  // wall-clock time of the step
  bool reused = false;      // taken from a Workbench's cache instead of computed
};
using HandlesResult = StepResult<Eigen::VectorXi>;  // #V bone indices or -1
using WeightsResult = StepResult<Eigen::MatrixXd>;  // #V x K

class Workbench;

class Session {
 public:
  // A session of its own: every step is computed here, nothing is cached.
  Session(const Registry& registry, Character character);
  Session(const Registry& registry, std::shared_ptr<const Character> character);
  // A session of a Workbench: its character (shared, not copied), its defaults
  // and its cache of handles and weights (selectHandles and solveWeights by
  // method are computed once per workbench, whichever session asks first).
  explicit Session(std::shared_ptr<Workbench> workbench);
  ~Session();

  const Character& character() const { return *character_; }
  const std::shared_ptr<const Character>& sharedCharacter() const { return character_; }
  const Registry& registry() const { return registry_; }
  // The workbench this session was made on (null for a session of its own).
  const std::shared_ptr<Workbench>& workbench() const { return workbench_; }

  // Each step invalidates the ones after it. An empty method name is the step's
  // default (defaultSetup). Throw Error on unknown plugins or parameters and on
  // failures of the method; the session keeps its previous state for the step
  // that failed.
  // Whatever a plugin throws reaches the caller as a skinning::Error (type in
  // core) naming the plugin; std::bad_alloc says what was being computed and for
  // how large a mesh.
  void selectHandles(const MethodChoice& method);
  void setHandles(Eigen::VectorXi handles);  // e.g. loaded from a file
  void setHandles(HandlesResult handles);    // checked like the above
  // A solver that uses the character's own weights (Capabilities::
  // usesCharacterWeights) needs no handles; others need handles first.
  void solveWeights(const MethodChoice& method, const ProgressCallback& progress = {});
  void setWeights(Eigen::MatrixXd weights);  // #V x K, e.g. from a .dmat
  void setWeights(WeightsResult weights);    // checked like the above
  // Leaves example j out of the examples the next bindDeformer sees (leave-one-
  // out evaluation); -1 restores them all.
  void leaveOutExample(int j);
  void bindDeformer(const MethodChoice& method, const ProgressCallback& progress = {});

  bool hasHandles() const { return handles_.value != nullptr; }
  bool hasWeights() const { return weights_.value != nullptr; }
  bool hasDeformer() const { return deformer_ != nullptr; }
  const Eigen::VectorXi& handles() const;  // #V; Error when unset
  const Eigen::MatrixXd& weights() const;  // #V x K; Error when unset
  // How the handles and weights were made (method empty when a host set them, or
  // when the handles are the all -1 of a solver that needs none).
  const HandlesResult& handlesResult() const { return handles_; }
  const WeightsResult& weightsResult() const { return weights_; }
  Deformer& deformer();
  const DeformerInfo* deformerInfo() const { return deformerInfo_; }

  // Forward kinematics, then the bound deformer. V: #V x 3. The deformer's output
  // is checked: a wrong shape or a NaN/infinite coordinate is an Error naming the
  // plugin (the check is one pass over V, cheap next to any deformer).
  SkeletonPose pose(const PoseParameters& parameters) const;
  void deform(const PoseParameters& parameters, Eigen::MatrixXd& V);
  void deform(const SkeletonPose& pose, Eigen::MatrixXd& V);
  // The same in single precision (Deformer::deformFloat) into a buffer the host
  // owns: V must already be #V x 3 (e.g. a float32 .npy frame or numpy array);
  // another size is an Error before the deformer runs. Checked as above.
  void deform(const PoseParameters& parameters, Eigen::Ref<PositionsF> V);
  void deform(const SkeletonPose& pose, Eigen::Ref<PositionsF> V);
  const std::string& deformerName() const { return deformerMethod_.name; }
  const MethodChoice& deformerMethod() const { return deformerMethod_; }
  // The bound deformer's unposed examples (see Deformer), checked like deform().
  std::vector<Eigen::MatrixXd> unposedExamples();

  // Wall-clock milliseconds of the last selectHandles / solveWeights / bindDeformer.
  double handlesMilliseconds() const { return handles_.milliseconds; }
  double weightsMilliseconds() const { return weights_.milliseconds; }
  double bindMilliseconds() const { return bindMs_; }

 private:
  const std::vector<ExamplePose>& examplesToBind() const;

  const Registry& registry_;
  std::shared_ptr<const Character> character_;
  std::shared_ptr<Workbench> workbench_;  // null for a session of its own
  HandlesResult handles_;
  WeightsResult weights_;
  std::vector<ExamplePose> examplesLeftIn_;  // leaveOutExample's examples
  bool exampleLeftOut_ = false;
  std::unique_ptr<Deformer> deformer_;
  const DeformerInfo* deformerInfo_ = nullptr;
  MethodChoice deformerMethod_;
  double bindMs_ = 0;
};

// Whether a weight solver reads no handles: it returns the character's own
// weights (Capabilities::usesCharacterWeights) or fits the character's example
// shapes (a weight solver's Capabilities::needsExamples, e.g. `fit`). Hosts
// need not select handles for it.
inline bool ignoresHandles(const Capabilities& solver) { return solver.usesCharacterWeights || solver.needsExamples; }

// The plugin calls behind Session's steps and Workbench's cache, for one
// method on one character; `method` must name a plugin (no defaults here).
HandlesResult computeHandles(const Registry& registry, const Character& character, const MethodChoice& method);
WeightsResult computeWeights(const Registry& registry, const Character& character, const MethodChoice& method,
                             std::shared_ptr<const Eigen::VectorXi> handles, const ProgressCallback& progress = {});

// Opens a character the way every host does: a course-format folder
// (Character::load), or a file read by the character reader plugin registered
// for its extension (case-insensitive; where several readers take it, the most
// specialised, i.e. the one with the fewest extensions, wins; `reader` names one
// explicitly). `animation` chooses what Character::animation plays for files
// with clips (chooseAnimation). Throws Error for an unknown extension (naming
// the known ones) or clip.
Character loadCharacter(const Registry& registry, const std::filesystem::path& path, const std::string& animation = "",
                        const std::string& reader = "");

// Sets c.animation and c.animationChoice from c.clips, the same rule in every host:
//   ""          the default, one coherent motion: the only clip; with several,
//               the first clip when two clips animate the same property of a
//               node, else every clip at once (one motion split into one clip
//               per joint, as older exporters write it; "together");
//   "all"       every clip one after another on one timeline (ClipSequence);
//   "together"  every clip at once; an Error when two animate the same property;
//   "0", "1"... a clip by index, or a clip by its name.
// `file` names the character in errors. A character without clips keeps its
// course animation (choice must be empty or "all").
void chooseAnimation(Character& c, const std::string& choice, const std::string& file);

// Why c.clips cannot play at once: "clips 0 and 2 both animate the rotation of
// node 5 ('hip')" (or a clip that is not a NodeAnimation); empty when they can.
std::string clipOverlap(const Character& c);

// What c.animation plays, for hosts to show: "clip 0 'Survey' (3.4166667 s); the
// file has 3 clips (...)", "all: the 3 clips one after another (6.25 s)"; empty
// for course folders. Times read back to the same double.
std::string animationDescription(const Character& c);

// The character writer plugin registered for the extension of `path` (as for
// readers, the most specialised wins). Throws Error naming the known extensions.
const CharacterWriterInfo& writerFor(const Registry& registry, const std::filesystem::path& path);

// The project's default character (data/default): installed under
// <prefix>/share/skinning/data/default (found from libskinning_core.so's folder),
// else the source tree's data/default. Throws Error naming the places looked at.
std::filesystem::path defaultCharacterPath();

// Milliseconds elapsed since `start`.
double millisecondsSince(std::chrono::steady_clock::time_point start);

}  // namespace skinning
