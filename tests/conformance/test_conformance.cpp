// Plugin conformance: every plugin in the build tree's plugin directory is
// loaded through PluginManager and run against the contract of its interface
// (plugin/interfaces.h), by name, on the synthetic tube (always available) and
// on the hand dataset when ../shared is present. Deformers that need example
// shapes run on the context-aware dataset instead.
//
// The suites only use the interfaces: whatever plugins are built is what is
// tested. When no plugin of a kind is loaded, the suite has one test per
// contract item that is skipped with a message saying so.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>

#include "deformer_fixtures.h"
#include "scratch_folder.h"
#include "skinning/io/dmat.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/synthetic.h"
#include "test_data.h"

using namespace skinning;
namespace fs = std::filesystem;

namespace {

// What is under test, in this order:
//   SKINNING_CONFORMANCE_PLUGIN_FILES  colon-separated plugin files (what
//                                      `skinning test-plugin FILE.so` sets);
//   SKINNING_CONFORMANCE_PLUGIN_DIR    every plugin of one folder;
//   the build tree's plugin folder     (the ctest run), when it exists;
//   the default search path            (an installed skinning-conformance).
std::vector<fs::path> pluginFilesFromEnvironment() {
  std::vector<fs::path> files;
  if (const char* env = std::getenv("SKINNING_CONFORMANCE_PLUGIN_FILES"); env && *env) {
    std::string list = env;
    for (std::size_t start = 0; start <= list.size();) {
      std::size_t end = list.find(':', start);
      if (end == std::string::npos) end = list.size();
      if (end > start) files.emplace_back(list.substr(start, end - start));
      start = end + 1;
    }
  }
  return files;
}
const std::vector<fs::path> kPluginFiles = pluginFilesFromEnvironment();
const fs::path kPluginDir = [] {
  const char* env = std::getenv("SKINNING_CONFORMANCE_PLUGIN_DIR");
  return fs::path(env && *env ? env : SKINNING_CONFORMANCE_PLUGIN_DIR);
}();
const char* const kNone = "";  // parameter of the placeholder test when a kind has no plugin

std::string testedSource() {
  if (!kPluginFiles.empty()) {
    std::string list;
    for (const auto& f : kPluginFiles) list += (list.empty() ? "" : ", ") + f.string();
    return list;
  }
  return kPluginDir.string();
}

PluginManager& manager() {
  static PluginManager m;
  static const bool loaded = [] {
    std::error_code ec;
    if (!kPluginFiles.empty()) {
      for (const auto& f : kPluginFiles) m.loadLibrary(f);
    } else if (fs::is_directory(kPluginDir, ec)) {
      m.loadDirectory(kPluginDir);
    } else {
      m.loadDefaultPaths();
    }
    return true;
  }();
  (void)loaded;
  return m;
}

// The plugins on the default search path (the build tree's or the installed
// SDK's): where the deformer suites get harmonic weights when the plugins under
// test include no weight solver (one deformer tested alone).
PluginManager& helpers() {
  static PluginManager m;
  static const bool loaded = [] {
    m.loadDefaultPaths();
    return true;
  }();
  (void)loaded;
  return m;
}

template <class Interface>
std::vector<std::string> namesOf(const PluginList<Interface>& list) {
  std::vector<std::string> names;
  for (const auto& p : list.all()) names.push_back(p.name);
  if (names.empty()) names.push_back(kNone);
  return names;
}

std::string paramName(const ::testing::TestParamInfo<std::string>& info) {
  if (info.param.empty()) return "NoneLoaded";
  std::string s = info.param;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

std::string sci(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

#define SKIP_IF_NONE_LOADED(kind)                                                                            \
  if (GetParam().empty())                                                                                    \
  GTEST_SKIP() << "no " kind " plugin loaded from " << testedSource() << " (" << manager().failures().size() \
               << " libraries refused)"

// ---- characters ----------------------------------------------------------------

// The synthetic tube as a dataset folder: its handles are also written to
// <folder>/handles.dmat, so that selectors reading files (the `file` plugin)
// find them like in a real dataset.
struct TubeCharacter {
  SyntheticCharacter tube = makeTube();
  skinning::test::ScratchFolder folder{"conformance_tube"};
  TubeCharacter() {
    io::writeDmat(folder / "handles.dmat", Eigen::MatrixXi(tube.handles));
    tube.character.directory = folder.path();
  }
  const Character& character() const { return tube.character; }
};

const TubeCharacter& tube() {
  static const TubeCharacter t;
  return t;
}

// ---- weights for the deformers ---------------------------------------------------

// Documented fallback when no `harmonic` plugin is loaded (or it fails): for
// vertex i and bone k with distance d_ik to the bone segment, w_ik is
// proportional to 1 / d_ik^4; handle vertices get exactly 1 on their bone.
Eigen::MatrixXd inverseDistanceWeights(const Character& c, const Eigen::VectorXi& handles) {
  const Skeleton& s = c.skeleton;
  const Eigen::Index n = c.mesh.vertexCount();
  const int K = s.boneCount();
  Eigen::MatrixXd W(n, K);
  const double eps = 1e-9 * std::max(1e-300, boundingBoxDiagonal(c.mesh.V));
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d x = c.mesh.V.row(i).transpose();
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d h = s.heads().row(k).transpose(), d = (s.tails().row(k) - s.heads().row(k)).transpose();
      const double t = std::clamp((x - h).dot(d) / d.squaredNorm(), 0.0, 1.0);
      W(i, k) = 1.0 / std::pow(std::max(eps, (x - h - t * d).norm()), 4);
    }
    W.row(i) /= W.row(i).sum();
    if (handles(i) >= 0) {
      W.row(i).setZero();
      W(i, handles(i)) = 1.0;
    }
  }
  return W;
}

// Weights of a character for the deformer suites, computed once per process.
const Eigen::MatrixXd& deformerWeights(const std::string& key, const Character& c, const Eigen::VectorXi& handles) {
  static std::map<std::string, Eigen::MatrixXd> cache;
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Eigen::MatrixXd W;
  const auto* harmonic = manager().registry().weightSolvers.find("harmonic");
  if (!harmonic) harmonic = helpers().registry().weightSolvers.find("harmonic");
  if (harmonic) {
    try {
      W = harmonic->create(harmonic->defaults())->solve(c, handles);
      std::printf("[conformance] %s: weights from the harmonic plugin\n", key.c_str());
    } catch (const Error& e) {
      std::printf("[conformance] %s: harmonic failed (%s); inverse-distance weights instead\n", key.c_str(), e.what());
    }
  }
  if (W.size() == 0) {
    W = inverseDistanceWeights(c, handles);
    std::printf("[conformance] %s: inverse-distance fallback weights\n", key.c_str());
  }
  return cache.emplace(key, std::move(W)).first->second;
}

// ---- checks shared by the kinds ------------------------------------------------------

// The declaration: a description, parameters with unique names, help texts and
// defaults their own spec accepts, a factory that works with the defaults.
template <class Interface>
void checkDeclaration(const PluginInfo<Interface>& info) {
  EXPECT_FALSE(info.description.empty()) << "a one-line description";
  const auto& loaded = manager().libraries();
  EXPECT_NE(std::find(loaded.begin(), loaded.end(), info.library), loaded.end())
      << info.library << " is a library under test";
  std::set<std::string> names;
  ParameterSet params = info.defaults();
  for (const auto& spec : info.parameters) {
    SCOPED_TRACE("parameter " + spec.name);
    EXPECT_FALSE(spec.name.empty());
    EXPECT_EQ(spec.name.find_first_of(" =\t"), std::string::npos) << "usable as key=value";
    EXPECT_TRUE(names.insert(spec.name).second) << "declared twice";
    EXPECT_FALSE(spec.help.empty()) << "help text";
    EXPECT_NO_THROW(params.set(spec.name, spec.defaultValue)) << "the default must satisfy the declaration";
    EXPECT_NO_THROW(params.set(spec.name, params.toText(spec.name))) << "the displayed default must parse back";
    if (spec.type == ParameterType::Number || spec.type == ParameterType::Integer) {
      EXPECT_LE(spec.minimum, spec.maximum);
    }
    if (spec.type == ParameterType::Choice) {
      EXPECT_FALSE(spec.choices.empty());
    }
  }
  std::unique_ptr<Interface> instance;
  EXPECT_NO_THROW(instance = info.create(info.defaults()));
  EXPECT_NE(instance, nullptr);
}

// Records progress reports; returns `answer` (false requests cancellation).
struct ProgressLog {
  bool answer = true;
  int calls = 0;
  double smallest = 1.0, largest = 0.0;
  bool allFinite = true;
  ProgressCallback callback() {
    return [this](double fraction, std::string_view) {
      ++calls;
      allFinite = allFinite && std::isfinite(fraction);
      smallest = std::min(smallest, fraction);
      largest = std::max(largest, fraction);
      return answer;
    };
  }
  void expectValid() const {
    if (calls == 0) return;
    EXPECT_TRUE(allFinite);
    EXPECT_GE(smallest, 0.0) << "progress is a fraction in [0, 1]";
    EXPECT_LE(largest, 1.0) << "progress is a fraction in [0, 1]";
  }
};

void checkHandles(const Eigen::VectorXi& H, const Character& c) {
  ASSERT_EQ(H.size(), c.mesh.vertexCount()) << "one entry per vertex";
  EXPECT_GE(H.minCoeff(), -1) << "bone index or -1";
  EXPECT_LT(H.maxCoeff(), c.skeleton.boneCount()) << "bone index or -1";
  EXPECT_GT((H.array() >= 0).count(), 0) << "selects some handle vertices";
  std::string counts;
  for (int n : handleCounts(H, c.skeleton.boneCount())) counts += " " + std::to_string(n);
  ::testing::Test::RecordProperty("handles_per_bone", counts);
}

void checkWeights(const Eigen::MatrixXd& W, const Character& c, const Eigen::VectorXi& handles) {
  const Eigen::Index n = c.mesh.vertexCount();
  const int K = c.skeleton.boneCount();
  ASSERT_EQ(W.rows(), n) << "#V rows";
  ASSERT_EQ(W.cols(), K) << "K columns";
  ASSERT_TRUE(W.allFinite());
  EXPECT_GE(W.minCoeff(), 0.0) << "weights in [0, 1]";
  EXPECT_LE(W.maxCoeff(), 1.0) << "weights in [0, 1]";
  const double unity = (W.rowwise().sum().array() - 1.0).abs().maxCoeff();
  EXPECT_LE(unity, 1e-9) << "rows sum to 1";
  long ownNotOne = 0, otherNotZero = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (handles(i) < 0) continue;
    for (int k = 0; k < K; ++k) {
      if (k == handles(i) && W(i, k) != 1.0) ++ownNotOne;
      if (k != handles(i) && W(i, k) != 0.0) ++otherNotZero;
    }
  }
  EXPECT_EQ(ownNotOne, 0) << "handle vertices have weight exactly 1 on their bone";
  EXPECT_EQ(otherNotZero, 0) << "handle vertices have weight exactly 0 on the other bones";
}

// The loaded plugin named by the test parameter, of one kind.
const PluginList<HandleSelector>& pluginsOf(const HandleSelector*) { return manager().registry().handleSelectors; }
const PluginList<WeightSolver>& pluginsOf(const WeightSolver*) { return manager().registry().weightSolvers; }
const PluginList<Deformer>& pluginsOf(const Deformer*) { return manager().registry().deformers; }
const PluginList<CharacterReader>& pluginsOf(const CharacterReader*) { return manager().registry().characterReaders; }
const PluginList<CharacterWriter>& pluginsOf(const CharacterWriter*) { return manager().registry().characterWriters; }

template <class Interface>
class PluginConformance : public ::testing::TestWithParam<std::string> {
 protected:
  const PluginInfo<Interface>& info() const {
    return pluginsOf(static_cast<const Interface*>(nullptr)).get(GetParam(), "conformance");
  }
  std::unique_ptr<Interface> make() const { return info().create(info().defaults()); }
  std::unique_ptr<Interface> make(const ParameterSet& parameters) const { return info().create(parameters); }

  // The corners of the declaration: every parameter at its minimum and its
  // maximum (numbers, integers), each choice, both flag values, one at a time
  // with the others at their defaults. Labeled "name=value".
  std::vector<std::pair<std::string, ParameterSet>> corners() const {
    std::vector<std::pair<std::string, ParameterSet>> out;
    for (const auto& spec : info().parameters) {
      std::vector<std::string> values;
      switch (spec.type) {
        case ParameterType::Number: {
          char text[64];
          for (double v : {spec.minimum, spec.maximum}) {
            if (!std::isfinite(v)) continue;  // an open end has no corner
            std::snprintf(text, sizeof text, "%.17g", v);
            values.push_back(text);
          }
          break;
        }
        case ParameterType::Integer:
          for (double v : {spec.minimum, spec.maximum})
            if (std::isfinite(v)) values.push_back(std::to_string(static_cast<long long>(v)));
          break;
        case ParameterType::Choice:
          values = spec.choices;
          break;
        case ParameterType::Bool:
          values = {"true", "false"};
          break;
        default:
          break;  // file paths: no corner to take
      }
      for (const auto& value : values) {
        ParameterSet p = info().defaults();
        p.set(spec.name, value);
        out.emplace_back(spec.name + "=" + value, std::move(p));
      }
    }
    std::printf("[conformance] %s: %zu parameter corners\n", info().name.c_str(), out.size());
    return out;
  }
};

// ---- HandleSelector --------------------------------------------------------------------

class HandleSelectorConformance : public PluginConformance<HandleSelector> {};

TEST_P(HandleSelectorConformance, DeclarationIsConsistent) {
  SKIP_IF_NONE_LOADED("handle selector");
  checkDeclaration(info());
}

TEST_P(HandleSelectorConformance, SelectsValidHandlesOnTheTube) {
  SKIP_IF_NONE_LOADED("handle selector");
  checkHandles(make()->select(tube().character()), tube().character());
}

TEST_P(HandleSelectorConformance, SelectsValidHandlesOnTheHand) {
  SKIP_IF_NONE_LOADED("handle selector");
  SKINNING_REQUIRE_DATASET(hand, "hand");
  checkHandles(make()->select(*hand), *hand);
}

TEST_P(HandleSelectorConformance, IsDeterministic) {
  SKIP_IF_NONE_LOADED("handle selector");
  EXPECT_EQ(make()->select(tube().character()), make()->select(tube().character()));
}

TEST_P(HandleSelectorConformance, EveryParameterCornerSelectsValidHandles) {
  SKIP_IF_NONE_LOADED("handle selector");
  for (const auto& [label, parameters] : corners()) {
    SCOPED_TRACE(label);
    std::unique_ptr<HandleSelector> selector;
    ASSERT_NO_THROW(selector = make(parameters)) << "a declared value must be accepted";
    checkHandles(selector->select(tube().character()), tube().character());
  }
}

INSTANTIATE_TEST_SUITE_P(Plugins, HandleSelectorConformance,
                         ::testing::ValuesIn(namesOf(manager().registry().handleSelectors)), paramName);

// ---- WeightSolver ----------------------------------------------------------------------

class WeightSolverConformance : public PluginConformance<WeightSolver> {
 protected:
  bool usesCharacterWeights() const { return info().capabilities.usesCharacterWeights; }
  // A weight solver's needsExamples: it fits Character::examples (`fit`).
  bool learnsFromExamples() const { return info().capabilities.needsExamples; }
  // A solver that returns the character's own weights gets a character that has
  // some (smooth along the tube's axis), and is not held to the handle contract.
  // So does a solver that learns from examples: without examples it fits the
  // character's own skin at its reference frames (the tube and the hand have
  // animations), and it reads no handles either.
  Character prepared(const Character& c) const {
    Character copy = c;
    if (!usesCharacterWeights() && !learnsFromExamples()) return copy;
    const int K = c.skeleton.boneCount();
    Eigen::MatrixXd W(c.mesh.vertexCount(), K);
    for (Eigen::Index i = 0; i < W.rows(); ++i)
      for (int k = 0; k < K; ++k) W(i, k) = 1.0 / (1.0 + (c.mesh.V.row(i) - c.skeleton.heads().row(k)).squaredNorm());
    copy.weights = W;
    return copy;
  }
  Eigen::VectorXi contractHandles(const Eigen::VectorXi& handles) const {
    return usesCharacterWeights() || learnsFromExamples() ? Eigen::VectorXi::Constant(handles.size(), -1) : handles;
  }
  void solveAndCheck(const Character& c, const Eigen::VectorXi& handles, const ProgressCallback& progress = {},
                     const ParameterSet* parameters = nullptr) {
    const Character input = prepared(c);
    const Eigen::MatrixXd W = (parameters ? make(*parameters) : make())->solve(input, handles, progress);
    checkWeights(W, input, contractHandles(handles));
  }
};

TEST_P(WeightSolverConformance, DeclarationIsConsistent) {
  SKIP_IF_NONE_LOADED("weight solver");
  checkDeclaration(info());
}

TEST_P(WeightSolverConformance, PartitionOfUnityOnTheTube) {
  SKIP_IF_NONE_LOADED("weight solver");
  ProgressLog progress;
  solveAndCheck(tube().character(), tube().tube.handles, progress.callback());
  progress.expectValid();
}

TEST_P(WeightSolverConformance, BonesWithoutHandlesAreAllowed) {
  // Several datasets have bones without reference handles (context-aware,
  // doozy, mousey, big_vegas): the contract still holds.
  SKIP_IF_NONE_LOADED("weight solver");
  Eigen::VectorXi handles = tube().tube.handles;
  for (Eigen::Index i = 0; i < handles.size(); ++i)
    if (handles(i) == 1) handles(i) = -1;
  solveAndCheck(tube().character(), handles);
}

TEST_P(WeightSolverConformance, PartitionOfUnityOnTheHand) {
  SKIP_IF_NONE_LOADED("weight solver");
  SKINNING_REQUIRE_DATASET(hand, "hand");
  const Eigen::VectorXi& handles = skinning::test::referenceHandles("hand");
  solveAndCheck(*hand, handles);
}

TEST_P(WeightSolverConformance, CancellationIsHonoured) {
  SKIP_IF_NONE_LOADED("weight solver");
  ProgressLog progress;
  progress.answer = false;
  bool cancelled = false;
  try {
    make()->solve(prepared(tube().character()), tube().tube.handles, progress.callback());
  } catch (const Cancelled&) {
    cancelled = true;
  }
  if (progress.calls == 0) GTEST_SKIP() << GetParam() << " reports no progress, so it cannot be cancelled";
  EXPECT_TRUE(cancelled) << "the progress callback returned false: solve() must throw skinning::Cancelled";
}

TEST_P(WeightSolverConformance, ALearnerWithoutTrainingDataIsAClearError) {
  // Like `file` without weights: a solver that learns from examples, given a
  // character with no examples and no skin of its own, throws an Error.
  SKIP_IF_NONE_LOADED("weight solver");
  if (!learnsFromExamples()) GTEST_SKIP() << GetParam() << " does not learn from examples";
  std::string message;
  try {
    make()->solve(tube().character(), tube().tube.handles);
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_FALSE(message.empty()) << "solve() must throw skinning::Error naming what is missing";
}

TEST_P(WeightSolverConformance, EveryParameterCornerKeepsTheContract) {
  SKIP_IF_NONE_LOADED("weight solver");
  for (const auto& [label, parameters] : corners()) {
    SCOPED_TRACE(label);
    solveAndCheck(tube().character(), tube().tube.handles, {}, &parameters);
  }
}

INSTANTIATE_TEST_SUITE_P(Plugins, WeightSolverConformance,
                         ::testing::ValuesIn(namesOf(manager().registry().weightSolvers)), paramName);

// ---- Deformer ----------------------------------------------------------------------------

class DeformerConformance : public PluginConformance<Deformer> {
 protected:
  bool needsExamples() const { return info().capabilities.needsExamples; }
  // Methods that fit their output in the least-squares sense (Poisson stitching)
  // reproduce positions only to the solver's accuracy; they declare it.
  double restTolerance() const { return info().capabilities.leastSquaresFit ? 1e-6 : 1e-9; }

  // A bound deformer on the tube (synthetic weights) or a dataset.
  struct Bound {
    const Character* character;
    const Eigen::MatrixXd* weights;
    const Eigen::VectorXi* handles;
    std::unique_ptr<Deformer> deformer;
    double diagonal;
    // Single-precision storage (a `precision` parameter set to float32, as lbs
    // and dqs declare it): exact contracts hold to float rounding only.
    bool singlePrecision = false;
  };
  static bool singlePrecision(const ParameterSet* parameters) {
    if (!parameters) return false;
    for (const ParameterSpec& spec : parameters->specs())
      if (spec.name == "precision" && spec.type == ParameterType::Choice)
        return parameters->text("precision") == "float32";
    return false;
  }
  double tolerance(const Bound& b) const { return b.singlePrecision ? 1e-6 : restTolerance(); }
  Bound bindOnTube(const ParameterSet* parameters = nullptr) const {
    const TubeCharacter& t = tube();
    Bound b{&t.character(),
            &deformerWeights("tube", t.character(), t.tube.handles),
            &t.tube.handles,
            parameters ? make(*parameters) : make(),
            boundingBoxDiagonal(t.character().mesh.V),
            singlePrecision(parameters)};
    b.deformer->bind({b.character->mesh, b.character->skeleton, *b.weights, *b.handles, b.character->examples});
    return b;
  }
  Bound bindOnDataset(const Character& c, const std::string& name, const ParameterSet* parameters = nullptr) const {
    const Eigen::VectorXi& handles = skinning::test::referenceHandles(name);
    Bound b{&c,
            &deformerWeights(name, c, handles),
            &handles,
            parameters ? make(*parameters) : make(),
            boundingBoxDiagonal(c.mesh.V),
            singlePrecision(parameters)};
    b.deformer->bind({c.mesh, c.skeleton, *b.weights, handles, c.examples});
    return b;
  }

  void expectRestPoseGivesRestMesh(Bound& b) const {
    Eigen::MatrixXd V(3, 1);  // wrong size on purpose: deform() resizes
    b.deformer->deform(skinning::test::restPose(b.character->skeleton), V);
    ASSERT_EQ(V.rows(), b.character->mesh.vertexCount());
    ASSERT_EQ(V.cols(), 3);
    ASSERT_TRUE(V.allFinite());
    const double error = skinning::test::maxRowDistance(V, b.character->mesh.V) / b.diagonal;
    RecordProperty("rest_error_over_diagonal", sci(error));
    EXPECT_LE(error, tolerance(b)) << "largest vertex error relative to the bounding-box diagonal";
  }

  // Root rotated about its head plus a world translation, every other bone at
  // rest: all bones carry the same rigid transform.
  static SkeletonPose wholeSkeletonMotion(const Skeleton& skeleton) {
    PoseParameters p = PoseParameters::rest(skeleton.boneCount());
    p.local[0] = Eigen::Quaterniond(Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.2, 1.0, -0.4).normalized()));
    p.worldTranslation = Eigen::Vector3d(0.3, -0.7, 1.1);
    return forwardKinematics(skeleton, p);
  }

  void expectFramesAreFinite(Bound& b) const {
    const Animation& a = *b.character->animation;
    const int step = std::max(1, a.frameCount() / 4);
    for (int l = 0; l < a.frameCount(); l += step) {
      for (double offset : {0.0, 0.5}) {
        if (l + offset > a.frameCount() - 1) continue;
        const PoseParameters p = a.sample(l + offset, a.frameCount() - 1.0);
        Eigen::MatrixXd V;
        b.deformer->deform(forwardKinematics(b.character->skeleton, p), V);
        ASSERT_EQ(V.rows(), b.character->mesh.vertexCount()) << "frame " << l + offset;
        ASSERT_EQ(V.cols(), 3);
        ASSERT_TRUE(V.allFinite()) << "frame " << l + offset;
        // Sanity: the deformed mesh stays within a few times the rest size of the skeleton.
        EXPECT_LT(skinning::test::maxRowDistance(V, b.character->mesh.V), 10 * b.diagonal) << "frame " << l + offset;
      }
    }
  }
};

#define SKIP_IF_NEEDS_EXAMPLES(where)                   \
  if (needsExamples())                                  \
  GTEST_SKIP() << GetParam()                            \
               << " needs example shapes, which " where \
                  " has not; it runs on "               \
                  "context-aware instead"

TEST_P(DeformerConformance, DeclarationIsConsistent) {
  SKIP_IF_NONE_LOADED("deformer");
  checkDeclaration(info());
}

TEST_P(DeformerConformance, RestPoseGivesTheRestMeshOnTheTube) {
  SKIP_IF_NONE_LOADED("deformer");
  SKIP_IF_NEEDS_EXAMPLES("the tube");
  Bound b = bindOnTube();
  expectRestPoseGivesRestMesh(b);
}

TEST_P(DeformerConformance, RestPoseGivesTheRestMeshOnTheHand) {
  SKIP_IF_NONE_LOADED("deformer");
  SKIP_IF_NEEDS_EXAMPLES("the hand");
  SKINNING_REQUIRE_DATASET(hand, "hand");
  Bound b = bindOnDataset(*hand, "hand");
  expectRestPoseGivesRestMesh(b);
}

TEST_P(DeformerConformance, AnimationFramesAreFiniteOnTheTube) {
  SKIP_IF_NONE_LOADED("deformer");
  SKIP_IF_NEEDS_EXAMPLES("the tube");
  Bound b = bindOnTube();
  expectFramesAreFinite(b);
}

TEST_P(DeformerConformance, AnimationFramesAreFiniteOnTheHand) {
  SKIP_IF_NONE_LOADED("deformer");
  SKIP_IF_NEEDS_EXAMPLES("the hand");
  SKINNING_REQUIRE_DATASET(hand, "hand");
  Bound b = bindOnDataset(*hand, "hand");
  expectFramesAreFinite(b);
}

TEST_P(DeformerConformance, RigidMotionOfTheWholeSkeletonMovesTheMeshRigidly) {
  // Root rotated about its head plus a world translation, every other bone at
  // rest: all bones carry the same rigid transform, and since the weights are a
  // partition of unity the mesh must follow it rigidly.
  SKIP_IF_NONE_LOADED("deformer");
  SKIP_IF_NEEDS_EXAMPLES("the tube");
  Bound b = bindOnTube();
  const SkeletonPose pose = wholeSkeletonMotion(b.character->skeleton);
  Eigen::MatrixXd V;
  b.deformer->deform(pose, V);
  ASSERT_EQ(V.rows(), b.character->mesh.vertexCount());
  const Eigen::MatrixXd expected = skinning::test::applyRigid(pose.bones[0], b.character->mesh.V);
  const double error = skinning::test::maxRowDistance(V, expected) / b.diagonal;
  RecordProperty("rigid_error_over_diagonal", sci(error));
  EXPECT_LE(error, restTolerance());
}

TEST_P(DeformerConformance, DeformDependsOnlyOnThePose) {
  // deform() may keep scratch state between frames, but the result of a pose
  // must not depend on the frames deformed before it.
  SKIP_IF_NONE_LOADED("deformer");
  SKIP_IF_NEEDS_EXAMPLES("the tube");
  Bound b = bindOnTube();
  const Animation& a = *b.character->animation;
  const SkeletonPose first = forwardKinematics(b.character->skeleton, a.frame(1));
  const SkeletonPose other = forwardKinematics(b.character->skeleton, a.frame(a.frameCount() - 1));
  Eigen::MatrixXd V1, V2, V3;
  b.deformer->deform(first, V1);
  b.deformer->deform(other, V2);
  b.deformer->deform(first, V3);
  EXPECT_GT(skinning::test::maxRowDistance(V1, V2), 1e-3 * b.diagonal) << "different poses give different shapes";
  EXPECT_LE(skinning::test::maxRowDistance(V1, V3), 1e-12 * b.diagonal);
}

TEST_P(DeformerConformance, BindCancellationIsHonoured) {
  SKIP_IF_NONE_LOADED("deformer");
  SKIP_IF_NEEDS_EXAMPLES("the tube");
  const TubeCharacter& t = tube();
  const Eigen::MatrixXd& W = deformerWeights("tube", t.character(), t.tube.handles);
  ProgressLog progress;
  progress.answer = false;
  bool cancelled = false;
  try {
    make()->bind({t.character().mesh, t.character().skeleton, W, t.tube.handles, t.character().examples},
                 progress.callback());
  } catch (const Cancelled&) {
    cancelled = true;
  }
  if (progress.calls == 0) GTEST_SKIP() << GetParam() << " reports no progress while binding";
  progress.expectValid();
  EXPECT_TRUE(cancelled) << "the progress callback returned false: bind() must throw skinning::Cancelled";
}

TEST_P(DeformerConformance, ReproducesTheExamplesAtTheirPoses) {
  // Deformers learning from examples, on the one dataset that has them. At an
  // example's pose the result is that example's shape (section 8.1.3, constraint
  // 2), up to the per-face stitching residual: RMS within 1% of the bounding box.
  SKIP_IF_NONE_LOADED("deformer");
  if (!needsExamples()) GTEST_SKIP() << GetParam() << " does not use example shapes";
  SKINNING_REQUIRE_DATASET(c, "context-aware");
  Bound b = bindOnDataset(*c, "context-aware");
  const auto unposed = b.deformer->unposedExamples();
  EXPECT_TRUE(unposed.empty() || unposed.size() == c->examples.size()) << "none, or one per example";
  for (const auto& U : unposed) {
    EXPECT_EQ(U.rows(), c->mesh.vertexCount());
    EXPECT_EQ(U.cols(), 3);
    EXPECT_TRUE(U.allFinite());
  }
  for (const auto& example : c->examples) {
    Eigen::MatrixXd V;
    b.deformer->deform(forwardKinematics(c->skeleton, example.pose), V);
    ASSERT_EQ(V.rows(), c->mesh.vertexCount()) << example.name;
    ASSERT_EQ(V.cols(), 3);
    ASSERT_TRUE(V.allFinite()) << example.name;
    const double rms = skinning::test::rmsRowDistance(V, example.V) / b.diagonal;
    RecordProperty(example.name + "_rms_over_diagonal", sci(rms));
    EXPECT_LE(rms, 0.01) << example.name;
  }
}

TEST_P(DeformerConformance, AnimationFramesAreFiniteOnContextAware) {
  SKIP_IF_NONE_LOADED("deformer");
  if (!needsExamples()) GTEST_SKIP() << GetParam() << " runs on the tube and the hand";
  SKINNING_REQUIRE_DATASET(c, "context-aware");
  Bound b = bindOnDataset(*c, "context-aware");
  expectFramesAreFinite(b);
}

// The float overload (Deformer's default, which rounds deform(), or a float
// kernel) agrees with deform() to float rounding: within 1e-6 of the bounding-box
// diagonal; it fills the host's #V x 3 buffer as it is and refuses one of
// another size (an Error, the buffer left as it was).
TEST_P(DeformerConformance, DeformFloatAgreesWithDeformToFloatRounding) {
  SKIP_IF_NONE_LOADED("deformer");
  const Character* examples = needsExamples() ? skinning::test::dataset("context-aware") : nullptr;
  if (needsExamples() && !examples) GTEST_SKIP() << GetParam() << " needs examples: context-aware is not present";
  Bound b = examples ? bindOnDataset(*examples, "context-aware") : bindOnTube();
  const Animation& a = *b.character->animation;
  const Eigen::Index n = b.character->mesh.vertexCount();
  double largest = 0;
  for (int l : {1, a.frameCount() - 1}) {
    const SkeletonPose pose = forwardKinematics(b.character->skeleton, a.frame(l));
    Eigen::MatrixXd V;
    b.deformer->deform(pose, V);
    PositionsF F = PositionsF::Zero(n, 3);
    b.deformer->deformFloat(pose, F);
    ASSERT_TRUE(F.allFinite()) << "frame " << l;
    largest = std::max(largest, skinning::test::maxRowDistance(F.cast<double>(), V) / b.diagonal);
  }
  RecordProperty("float_error_over_diagonal", sci(largest));
  EXPECT_LE(largest, 1e-6);
  for (Eigen::Index rows : {n - 1, n + 1}) {
    PositionsF wrong = PositionsF::Constant(rows, 3, 5.0f);
    EXPECT_THROW(b.deformer->deformFloat(skinning::test::restPose(b.character->skeleton), wrong), Error)
        << rows << " rows";
    EXPECT_TRUE((wrong.array() == 5.0f).all()) << "a refused buffer is left as it was";
  }
}

// Every declared corner binds and gives finite frames of the right shape. The
// rest pose is reproduced at the corners too, except where a parameter switches
// the rest shape out of the fit (context's include-rest=false), which only
// needs finite frames; and deformers without examples (on the tube) move the
// mesh rigidly under a rigid motion of the whole skeleton at every corner. A
// corner with precision=float32 is held to 1e-6 of the diagonal there.
TEST_P(DeformerConformance, EveryParameterCornerBindsAndDeforms) {
  SKIP_IF_NONE_LOADED("deformer");
  const Character* examples = needsExamples() ? skinning::test::dataset("context-aware") : nullptr;
  if (needsExamples() && !examples) GTEST_SKIP() << GetParam() << " needs examples: context-aware is not present";
  for (const auto& [label, parameters] : corners()) {
    SCOPED_TRACE(label);
    Bound b = examples ? bindOnDataset(*examples, "context-aware", &parameters) : bindOnTube(&parameters);
    expectFramesAreFinite(b);
    if (label != "include-rest=false") expectRestPoseGivesRestMesh(b);
    if (examples) continue;
    const SkeletonPose pose = wholeSkeletonMotion(b.character->skeleton);
    Eigen::MatrixXd V;
    b.deformer->deform(pose, V);
    ASSERT_EQ(V.rows(), b.character->mesh.vertexCount());
    EXPECT_LE(
        skinning::test::maxRowDistance(V, skinning::test::applyRigid(pose.bones[0], b.character->mesh.V)) / b.diagonal,
        tolerance(b))
        << "rigid motion of the whole skeleton";
  }
}

INSTANTIATE_TEST_SUITE_P(Plugins, DeformerConformance, ::testing::ValuesIn(namesOf(manager().registry().deformers)),
                         paramName);

// ---- CharacterReader and CharacterWriter (formats) -------------------------------------

namespace {
// Extensions are how hosts choose a format plugin: lower case, with the dot.
template <class Interface>
void checkExtensions(const PluginInfo<Interface>& info) {
  EXPECT_FALSE(info.fileExtensions.empty()) << "a format plugin declares the extensions it takes";
  for (const auto& e : info.fileExtensions) {
    EXPECT_TRUE(e.size() >= 2 && e[0] == '.') << e;
    for (char c : e) EXPECT_FALSE(std::isupper(static_cast<unsigned char>(c))) << e;
  }
}
}  // namespace

class CharacterReaderConformance : public PluginConformance<CharacterReader> {};

TEST_P(CharacterReaderConformance, DeclarationIsConsistent) {
  SKIP_IF_NONE_LOADED("character reader");
  checkDeclaration(info());
  checkExtensions(info());
}

// The contract: a malformed, missing or wrong kind of file is a skinning::Error
// naming the file, never a crash or another exception.
TEST_P(CharacterReaderConformance, BadFilesAreErrorsNamingTheFile) {
  SKIP_IF_NONE_LOADED("character reader");
  const skinning::test::ScratchFolder dir("conformance_reader");
  for (const auto& extension : info().fileExtensions) {
    const fs::path garbage = dir / ("garbage" + extension), empty = dir / ("empty" + extension),
                   missing = dir / ("missing" + extension), folder = dir / ("folder" + extension);
    std::ofstream(garbage) << "this is not a character file\n\x01\x02";
    std::ofstream(empty).flush();
    fs::create_directories(folder);
    for (const fs::path& file : {garbage, empty, missing, folder}) {
      SCOPED_TRACE(file.string());
      try {
        make()->read(file);
        ADD_FAILURE() << "read() accepted a bad file";
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(file.filename().string()), std::string::npos) << e.what();
      } catch (...) {
        ADD_FAILURE() << "read() threw something other than skinning::Error";
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Plugins, CharacterReaderConformance,
                         ::testing::ValuesIn(namesOf(manager().registry().characterReaders)), paramName);

class CharacterWriterConformance : public PluginConformance<CharacterWriter> {};

TEST_P(CharacterWriterConformance, DeclarationIsConsistent) {
  SKIP_IF_NONE_LOADED("character writer");
  checkDeclaration(info());
  checkExtensions(info());
}

// All or nothing: a write that cannot finish is an Error and leaves the earlier
// file as it was; a write that can finishes with a non-empty file.
TEST_P(CharacterWriterConformance, WritesAllOrNothing) {
  SKIP_IF_NONE_LOADED("character writer");
  const Character& c = tube().character();
  const PoseParameters rest = PoseParameters::rest(c.skeleton.boneCount());
  const CharacterExport what{c,          skinning::test::tubeRampWeights(tube().tube, 0.3),
                             {0.0, 1.0}, {rest, c.animation->frame(1)},
                             {},         "conformance",
                             {},         1.0};
  const skinning::test::ScratchFolder dir("conformance_writer");
  for (const auto& extension : info().fileExtensions) {
    SCOPED_TRACE(extension);
    const fs::path out = dir / ("out" + extension);
    std::ofstream(out) << "earlier result";
    CharacterExport broken = what;
    broken.times = {1.0, 0.0};  // not increasing
    EXPECT_THROW(make()->write(out, broken), Error);
    std::ifstream in(out);
    std::string earlier;
    std::getline(in, earlier);
    EXPECT_EQ(earlier, "earlier result") << "a failed write must leave the earlier file";
    ASSERT_NO_THROW(make()->write(out, what));
    EXPECT_GT(fs::file_size(out), 100u);
  }
  EXPECT_THROW(make()->write("/dev/full", what), Error);
}

INSTANTIATE_TEST_SUITE_P(Plugins, CharacterWriterConformance,
                         ::testing::ValuesIn(namesOf(manager().registry().characterWriters)), paramName);

}  // namespace

// ---- the plugin directory itself ------------------------------------------------------------

TEST(PluginDirectory, EveryLibraryLoads) {
  std::string refused;
  for (const auto& f : manager().failures()) refused += "\n  " + f.file + ": " + f.reason;
  EXPECT_TRUE(manager().failures().empty()) << "refused libraries:" << refused;
  EXPECT_FALSE(manager().libraries().empty()) << "no plugin in " << testedSource();
}

TEST(PluginDirectory, HoldsNoTestPlugins) {
  // tests/core builds deliberately broken plugins; they must stay out of here.
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(kPluginDir, ec))
    EXPECT_FALSE(e.path().filename().string().rfind("skinning_plugin_test_", 0) == 0) << "test plugin " << e.path();
}
