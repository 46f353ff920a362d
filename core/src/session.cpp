#include "skinning/session.h"

#if defined(__GLIBCXX__)
#include <cxxabi.h>
#endif

#include <algorithm>
#include <cctype>
#include <new>

#include "skinning/error.h"
#include "skinning/io/number_parsing.h"
#include "skinning/node_animation.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/workbench.h"

namespace skinning {
namespace {

// Runs one call into a plugin. Errors of the framework's own types pass through
// (their types live in core); anything else the plugin throws becomes an Error
// that names the plugin, so hosts never hold an exception whose type lives in a
// plugin library, and a user always learns which method failed.
//
// A thread cancellation (abi::__forced_unwind) passes through. Its handler
// binds a reference to an "exception" without an object, which UBSan's null
// check reports although it is the documented way to let the unwind go on:
// that one check is off for this function.
#if defined(__GLIBCXX__)
#define SKINNING_FORCED_UNWIND_HANDLER __attribute__((no_sanitize("null")))
#else
#define SKINNING_FORCED_UNWIND_HANDLER
#endif
template <class F>
SKINNING_FORCED_UNWIND_HANDLER auto callPlugin(const char* kind, const std::string& name, const std::string& what,
                                               F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw Error(std::string(kind) + " '" + name + "': out of memory while " + what);
#if defined(__GLIBCXX__)
  } catch (const abi::__forced_unwind&) {
    // The thread is being cancelled (pthread_exit, e.g. a Python daemon thread
    // at interpreter exit, from a progress callback): that unwinding must go on.
    throw;
#endif
  } catch (...) {
    throw Error(std::string(kind) + " '" + name + "' failed while " + what + ": " + currentExceptionMessage());
  }
}

std::string sizeText(const Character& c) {
  return std::to_string(c.mesh.vertexCount()) + " vertices, " + std::to_string(c.mesh.faceCount()) + " faces, " +
         std::to_string(c.skeleton.boneCount()) + " bones";
}

// Handles and weights are checked where they are made and where a host sets
// them, so neither a session nor the Workbench's cache ever holds wrong ones.
void checkHandles(const Character& c, const Eigen::VectorXi& handles) {
  const int K = c.skeleton.boneCount();
  if (handles.size() != c.mesh.vertexCount())
    throw Error("handles: expected " + std::to_string(c.mesh.vertexCount()) + " entries, got " +
                std::to_string(handles.size()));
  if (handles.size() > 0 && (handles.minCoeff() < -1 || handles.maxCoeff() >= K))
    throw Error("handles: bone index outside -1.." + std::to_string(K - 1));
}

void checkWeights(const Character& c, const Eigen::MatrixXd& W) {
  if (W.rows() != c.mesh.vertexCount() || W.cols() != c.skeleton.boneCount())
    throw Error("weights: expected a " + std::to_string(c.mesh.vertexCount()) + " x " +
                std::to_string(c.skeleton.boneCount()) + " matrix, got " + std::to_string(W.rows()) + " x " +
                std::to_string(W.cols()));
  if (!W.allFinite()) throw Error("weights contain NaN or infinite values");
}

// One step of a method plugin: `run(plugin)` timed, the plugin's statistics
// taken right after, the result checked by `check`.
template <class T, class Plugin, class Run, class Check>
StepResult<T> runStep(const char* kind, const MethodChoice& method, const std::string& what,
                      std::unique_ptr<Plugin> plugin, Run&& run, Check&& check) {
  const auto start = std::chrono::steady_clock::now();
  T value = callPlugin(kind, method.name, what, [&] { return run(*plugin); });
  StepResult<T> result;
  result.milliseconds = millisecondsSince(start);
  result.statistics = callPlugin(kind, method.name, "reporting statistics", [&] { return plugin->statistics(); });
  check(value);
  result.value = std::make_shared<const T>(std::move(value));
  result.method = method;
  return result;
}

}  // namespace

namespace {
std::string lowerExtension(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  for (char& ch : extension) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return extension;
}

// The plugin of `list` that takes `extension`, the one with the fewest extensions
// when several do; nullptr if none. `known` collects every extension taken.
template <class Interface>
const PluginInfo<Interface>* pluginForExtension(const PluginList<Interface>& list, const std::string& extension,
                                                std::string& known) {
  const PluginInfo<Interface>* chosen = nullptr;
  for (const auto& info : list.all()) {
    for (const auto& e : info.fileExtensions) known += " " + e;
    const bool takes =
        std::find(info.fileExtensions.begin(), info.fileExtensions.end(), extension) != info.fileExtensions.end();
    if (takes && (!chosen || info.fileExtensions.size() < chosen->fileExtensions.size())) chosen = &info;
  }
  return chosen;
}
}  // namespace

const CharacterWriterInfo& writerFor(const Registry& registry, const std::filesystem::path& path) {
  std::string known;
  const std::string extension = lowerExtension(path);
  if (const auto* info = pluginForExtension(registry.characterWriters, extension, known)) return *info;
  throw Error(path.string() + ": no character writer for '" + extension +
              "' files (loaded writers take:" + (known.empty() ? " none" : known) + ")");
}

Character loadCharacter(const Registry& registry, const std::filesystem::path& path, const std::string& animation,
                        const std::string& reader) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec) && reader.empty()) {
    Character c = Character::load(path);
    chooseAnimation(c, animation, path.string());
    return c;
  }
  if (!fs::exists(path, ec)) throw FileError(path.string(), 0, "no such file or folder");
  const std::string extension = lowerExtension(path);
  const CharacterReaderInfo* chosen = nullptr;
  if (!reader.empty()) {
    chosen = &registry.characterReaders.get(reader, "character reader");
  } else {
    std::string known;
    chosen = pluginForExtension(registry.characterReaders, extension, known);
    if (!chosen)
      throw FileError(path.string(), 0,
                      "no character reader for '" + extension + "' files (loaded readers take:" +
                          (known.empty() ? " none" : known) + "; a course dataset is a folder)");
  }
  auto instance =
      callPlugin("character reader", chosen->name, "being created", [&] { return chosen->create(chosen->defaults()); });
  Character c =
      callPlugin("character reader", chosen->name, "reading " + path.string(), [&] { return instance->read(path); });
  const int K = c.skeleton.boneCount();
  if (c.weights && (c.weights->rows() != c.mesh.vertexCount() || c.weights->cols() != K || !c.weights->allFinite()))
    throw Error("character reader '" + chosen->name + "' returned weights that are not a finite #V x K matrix");
  for (const auto& clip : c.clips)
    if (!clip.clip || clip.clip->boneCount() != K)
      throw Error("character reader '" + chosen->name + "' returned clip '" + clip.name + "' for another skeleton");
  chooseAnimation(c, animation, path.string());
  return c;
}

std::string clipOverlap(const Character& c) {
  std::vector<std::shared_ptr<const NodeAnimation>> nodeClips;
  for (const auto& clip : c.clips) {
    auto n = std::dynamic_pointer_cast<const NodeAnimation>(clip.clip);
    if (!n) return "clip '" + clip.name + "' is not a node animation";
    nodeClips.push_back(std::move(n));
  }
  for (std::size_t i = 0; i < nodeClips.size(); ++i)
    for (std::size_t j = i + 1; j < nodeClips.size(); ++j)
      if (std::string shared = sharedTrack(*nodeClips[i], *nodeClips[j]); !shared.empty())
        return "clips " + std::to_string(i) + " and " + std::to_string(j) + " both animate " + shared;
  return {};
}

void chooseAnimation(Character& c, const std::string& choice, const std::string& file) {
  if (c.clips.empty()) {  // a course folder: its frames play; "all" of them is what plays anyway
    if (!choice.empty() && choice != "all")
      throw Error(file + ": --animation " + choice + " chooses a clip of an imported file, but the character has none");
    return;
  }
  c.animation.reset();
  c.animationChoice.clear();
  auto play = [&](std::shared_ptr<const PoseClip> clip, std::string what) {
    c.animation = Animation(std::move(clip));
    c.animationChoice = std::move(what);
  };
  std::string wanted = choice;
  const std::string overlap = c.clips.size() > 1 && (wanted.empty() || wanted == "together") ? clipOverlap(c) : "";
  if (wanted.empty()) wanted = c.clips.size() == 1 || !overlap.empty() ? "0" : "together";
  if (wanted == "all") {
    std::vector<std::shared_ptr<const PoseClip>> parts;
    for (const auto& clip : c.clips) parts.push_back(clip.clip);
    play(c.clips.size() == 1 ? parts.front() : std::make_shared<ClipSequence>(std::move(parts)), "all");
    return;
  }
  if (wanted == "together") {
    if (c.clips.size() == 1) return play(c.clips.front().clip, "together");
    if (!overlap.empty())
      throw Error(file + ": --animation together plays every clip at once, but " + overlap +
                  "; play them one after another (--animation all) or one by one (an index or a name)");
    std::vector<std::shared_ptr<const NodeAnimation>> nodeClips;
    for (const auto& clip : c.clips) nodeClips.push_back(std::dynamic_pointer_cast<const NodeAnimation>(clip.clip));
    play(NodeAnimation::combine(nodeClips, c.skeleton, "together"), "together");
    return;
  }
  long long index = -1;
  if (io::parseInteger(wanted, index) == io::NumberStatus::Ok) {
    if (index < 0 || index >= static_cast<long long>(c.clips.size()))
      throw Error(file + ": animation " + wanted + " does not exist (the file has " + std::to_string(c.clips.size()) +
                  " clips, 0.." + std::to_string(c.clips.size() - 1) + ")");
    play(c.clips[static_cast<std::size_t>(index)].clip, std::to_string(index));
    return;
  }
  std::string names;
  for (std::size_t i = 0; i < c.clips.size(); ++i) {
    if (c.clips[i].name == wanted) return play(c.clips[i].clip, std::to_string(i));
    names += (names.empty() ? "" : ", ") + ("'" + c.clips[i].name + "'");
  }
  throw Error(file + ": no animation named '" + wanted + "' (clips: " + names + "; or all, together)");
}

std::string animationDescription(const Character& c) {
  if (!c.animation || c.animationChoice.empty()) return {};
  const std::string duration = " (" + io::exactText(c.animation->defaultDuration()) + " s)";
  const std::string count = std::to_string(c.clips.size());
  if (c.animationChoice == "all")
    return c.clips.size() == 1 ? "all: its one clip '" + c.clips.front().name + "'" + duration
                               : "all: the " + count + " clips one after another" + duration;
  if (c.animationChoice == "together") return "together: the " + count + " clips at once" + duration;
  long long index = 0;
  io::parseInteger(c.animationChoice, index);
  std::string text =
      "clip " + c.animationChoice + " '" + c.clips[static_cast<std::size_t>(index)].name + "'" + duration;
  if (c.clips.size() > 1) text += "; the file has " + count + " clips (--animation NAME, all, or together)";
  return text;
}

std::filesystem::path defaultCharacterPath() {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  if (const fs::path lib = PluginManager::coreLibraryDirectory(); !lib.empty())
    candidates.push_back(lib.parent_path() / "share" / "skinning" / "data" / "default");
#ifdef SKINNING_SOURCE_DATA_DIR
  candidates.push_back(fs::path(SKINNING_SOURCE_DATA_DIR) / "default");
#endif
  std::string looked;
  for (const fs::path& candidate : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(candidate / "rest.obj", ec)) return candidate;
    looked += (looked.empty() ? "" : ", ") + candidate.string();
  }
  throw Error("the default character was not found (looked in " + looked + ")");
}

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

HandlesResult computeHandles(const Registry& registry, const Character& character, const MethodChoice& method) {
  auto selector = callPlugin("handle selector", method.name, "being created", [&] {
    return registry.handleSelectors.create(method.name, method.parameters, "handle selector");
  });
  return runStep<Eigen::VectorXi>(
      "handle selector", method, "selecting handles (" + sizeText(character) + ")", std::move(selector),
      [&](HandleSelector& h) { return h.select(character); },
      [&](const Eigen::VectorXi& H) { checkHandles(character, H); });
}

WeightsResult computeWeights(const Registry& registry, const Character& character, const MethodChoice& method,
                             std::shared_ptr<const Eigen::VectorXi> handles, const ProgressCallback& progress) {
  const WeightSolverInfo& info = registry.weightSolvers.get(method.name, "weight solver");
  if (!handles && ignoresHandles(info.capabilities))  // the solver ignores them
    handles = std::make_shared<const Eigen::VectorXi>(Eigen::VectorXi::Constant(character.mesh.vertexCount(), -1));
  if (!handles) throw Error("solve weights: select handles first");
  checkHandles(character, *handles);
  auto solver = callPlugin("weight solver", method.name, "being created", [&] {
    return registry.weightSolvers.create(method.name, method.parameters, "weight solver");
  });
  return runStep<Eigen::MatrixXd>(
      "weight solver", method, "solving weights (" + sizeText(character) + ")", std::move(solver),
      [&](WeightSolver& w) { return w.solve(character, *handles, progress); },
      [&](const Eigen::MatrixXd& W) { checkWeights(character, W); });
}

namespace {
MethodChoice withDefaultName(MethodChoice method, const std::string& name) {
  if (method.name.empty()) method.name = name;
  return method;
}
}  // namespace

Session::Session(const Registry& registry, Character character)
    : Session(registry, std::make_shared<const Character>(std::move(character))) {}

Session::Session(const Registry& registry, std::shared_ptr<const Character> character)
    : registry_(registry), character_(std::move(character)) {
  if (!character_) throw Error("Session: no character");
}

Session::Session(std::shared_ptr<Workbench> workbench)
    : registry_(workbench->registry()), character_(workbench->sharedCharacter()), workbench_(std::move(workbench)) {}

Session::~Session() = default;

const Eigen::VectorXi& Session::handles() const {
  if (!handles_.value) throw Error("no handles selected");
  return *handles_.value;
}

const Eigen::MatrixXd& Session::weights() const {
  if (!weights_.value) throw Error("no weights computed");
  return *weights_.value;
}

void Session::selectHandles(const MethodChoice& choice) {
  const MethodChoice method = withDefaultName(choice, defaultHandleSelector(*character_));
  setHandles(workbench_ ? workbench_->handles(method) : computeHandles(registry_, *character_, method));
}

void Session::setHandles(Eigen::VectorXi handles) {
  HandlesResult result;
  result.value = std::make_shared<const Eigen::VectorXi>(std::move(handles));
  setHandles(std::move(result));
}

void Session::setHandles(HandlesResult result) {
  if (!result.value) throw Error("handles: none given");
  checkHandles(*character_, *result.value);
  handles_ = std::move(result);
  weights_ = {};
  deformer_.reset();
  deformerInfo_ = nullptr;
}

void Session::solveWeights(const MethodChoice& choice, const ProgressCallback& progress) {
  const MethodChoice method = withDefaultName(choice, kDefaultWeightSolver);
  const WeightSolverInfo& info = registry_.weightSolvers.get(method.name, "weight solver");
  const bool noHandles = ignoresHandles(info.capabilities);
  if (!hasHandles() && !noHandles) throw Error("solve weights: select handles first");
  // Through the workbench's cache when the handles are known by method (or not needed).
  WeightsResult result = workbench_ && (noHandles || !handles_.method.name.empty())
                             ? workbench_->weights(handles_.method, method, progress)
                             : computeWeights(registry_, *character_, method, handles_.value, progress);
  setWeights(std::move(result));  // keeps the handles
}

void Session::setWeights(Eigen::MatrixXd W) {
  WeightsResult result;
  result.value = std::make_shared<const Eigen::MatrixXd>(std::move(W));
  setWeights(std::move(result));
}

void Session::setWeights(WeightsResult result) {
  if (!result.value) throw Error("weights: none given");
  checkWeights(*character_, *result.value);
  if (!handles_.value)
    handles_.value = std::make_shared<const Eigen::VectorXi>(Eigen::VectorXi::Constant(result.value->rows(), -1));
  weights_ = std::move(result);
  deformer_.reset();
  deformerInfo_ = nullptr;
}

void Session::leaveOutExample(int j) {
  const auto& all = character_->examples;
  if (j >= static_cast<int>(all.size()))
    throw Error("leave out example " + std::to_string(j) + ": the character has " + std::to_string(all.size()));
  exampleLeftOut_ = j >= 0;
  examplesLeftIn_.clear();
  deformer_.reset();  // bound to the other examples
  deformerInfo_ = nullptr;
  if (!exampleLeftOut_) return;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i) != j) examplesLeftIn_.push_back(all[i]);
}

const std::vector<ExamplePose>& Session::examplesToBind() const {
  return exampleLeftOut_ ? examplesLeftIn_ : character_->examples;
}

void Session::bindDeformer(const MethodChoice& choice, const ProgressCallback& progress) {
  const MethodChoice method = withDefaultName(choice, kDefaultDeformer);
  if (!hasWeights()) throw Error("bind deformer: compute weights first");
  const DeformerInfo& info = registry_.deformers.get(method.name, "deformer");
  const std::vector<ExamplePose>& examples = examplesToBind();
  if (info.capabilities.needsExamples && examples.empty())
    throw Error("deformer '" + method.name + "' needs example poses (eg*.obj / eg*.dmat in " +
                character_->directory.string() + "), and " +
                (exampleLeftOut_ ? "none is left after leaving one out" : "this character has none"));
  auto deformer = callPlugin("deformer", method.name, "being created",
                             [&] { return registry_.deformers.create(method.name, method.parameters, "deformer"); });
  const auto start = std::chrono::steady_clock::now();
  callPlugin("deformer", method.name, "binding (" + sizeText(*character_) + ")", [&] {
    deformer->bind({character_->mesh, character_->skeleton, *weights_.value, *handles_.value, examples}, progress);
  });
  bindMs_ = millisecondsSince(start);
  deformer_ = std::move(deformer);
  deformerInfo_ = &info;
  deformerMethod_ = method;
}

Deformer& Session::deformer() {
  if (!deformer_) throw Error("no deformer bound");
  return *deformer_;
}

SkeletonPose Session::pose(const PoseParameters& parameters) const {
  return forwardKinematics(character_->skeleton, parameters);
}

void Session::deform(const PoseParameters& parameters, Eigen::MatrixXd& V) { deform(pose(parameters), V); }

std::vector<Eigen::MatrixXd> Session::unposedExamples() {
  Deformer& d = deformer();
  auto unposed =
      callPlugin("deformer", deformerMethod_.name, "unposing the examples", [&] { return d.unposedExamples(); });
  if (unposed.empty()) return unposed;
  const std::vector<ExamplePose>& examples = examplesToBind();
  if (unposed.size() != examples.size())
    throw Error("deformer '" + deformerMethod_.name + "' returned " + std::to_string(unposed.size()) +
                " unposed examples for " + std::to_string(examples.size()) + " examples");
  for (std::size_t j = 0; j < unposed.size(); ++j)
    if (unposed[j].rows() != character_->mesh.vertexCount() || unposed[j].cols() != 3 || !unposed[j].allFinite())
      throw Error("deformer '" + deformerMethod_.name + "' returned an unposed " + examples[j].name +
                  " that is not a finite " + std::to_string(character_->mesh.vertexCount()) + " x 3 matrix");
  return unposed;
}

namespace {

// Error naming the deformer when V (#V x 3) holds a NaN or infinite coordinate.
template <class Positions>
void checkFinite(const Positions& V, const std::string& deformer) {
  if (V.allFinite()) return;
  const Eigen::Index n = V.rows();
  Eigen::Index bad = 0, first = -1;
  for (Eigen::Index i = 0; i < n; ++i)
    if (!V.row(i).allFinite()) {
      if (first < 0) first = i;
      ++bad;
    }
  throw Error("deformer '" + deformer + "' returned NaN or infinite coordinates for " + std::to_string(bad) + " of " +
              std::to_string(n) + " vertices (first: vertex " + std::to_string(first) + ")");
}

}  // namespace

void Session::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  Deformer& d = deformer();
  callPlugin("deformer", deformerMethod_.name, "deforming", [&] { d.deform(pose, V); });
  const Eigen::Index n = character_->mesh.vertexCount();
  if (V.rows() != n || V.cols() != 3)
    throw Error("deformer '" + deformerMethod_.name + "' returned a " + std::to_string(V.rows()) + " x " +
                std::to_string(V.cols()) + " matrix, expected " + std::to_string(n) + " x 3 (one row per vertex)");
  checkFinite(V, deformerMethod_.name);
}

void Session::deform(const PoseParameters& parameters, Eigen::Ref<PositionsF> V) { deform(pose(parameters), V); }

void Session::deform(const SkeletonPose& pose, Eigen::Ref<PositionsF> V) {
  Deformer& d = deformer();
  const Eigen::Index n = character_->mesh.vertexCount();
  if (V.rows() != n)
    throw Error("deform: the float output is " + std::to_string(V.rows()) + " x 3, expected " + std::to_string(n) +
                " x 3 (one row per vertex)");
  callPlugin("deformer", deformerMethod_.name, "deforming", [&] { d.deformFloat(pose, V); });
  checkFinite(V, deformerMethod_.name);
}

}  // namespace skinning
