// The Workbench (core/include/skinning/workbench.h): one shared character, the
// defaults and the character-weights rule in one place, handles and weights
// computed once per method even when several threads ask at once. The methods
// here are small counting plugins registered in-process, so the tests see
// exactly how often each step ran.
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "skinning/error.h"
#include "skinning/synthetic.h"
#include "skinning/workbench.h"

namespace skinning {
namespace {

struct Counts {
  std::atomic<int> selections{0}, solves{0}, binds{0};
};

// Handles: the tube's own (the parameter only makes distinct methods).
class CountingSelector : public HandleSelector {
 public:
  CountingSelector(Counts& counts, Eigen::VectorXi handles) : counts_(counts), handles_(std::move(handles)) {}
  Eigen::VectorXi select(const Character&) override {
    ++counts_.selections;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // long enough for a second thread to arrive
    return handles_;
  }
  Statistics statistics() const override { return {{"selected", 1.0}}; }

 private:
  Counts& counts_;
  Eigen::VectorXi handles_;
};

// Weights: 1 for the handle's bone, uniform elsewhere. Cancels when the
// progress callback says so.
class CountingSolver : public WeightSolver {
 public:
  explicit CountingSolver(Counts& counts) : counts_(counts) {}
  Eigen::MatrixXd solve(const Character& c, const Eigen::VectorXi& handles, const ProgressCallback& progress) override {
    ++counts_.solves;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (progress && !progress(0.5, "solving")) throw Cancelled();
    const int K = c.skeleton.boneCount();
    Eigen::MatrixXd W = Eigen::MatrixXd::Constant(c.mesh.vertexCount(), K, 1.0 / K);
    for (Eigen::Index i = 0; i < handles.size(); ++i)
      if (handles(i) >= 0) {
        W.row(i).setZero();
        W(i, handles(i)) = 1.0;
      }
    return W;
  }

 private:
  Counts& counts_;
};

class CountingDeformer : public Deformer {
 public:
  explicit CountingDeformer(Counts& counts) : counts_(counts) {}
  void bind(const BindInput& input, const ProgressCallback&) override {
    ++counts_.binds;
    rest_ = input.rest.V;
    examples_ = input.examples.size();
  }
  void deform(const SkeletonPose&, Eigen::MatrixXd& V) override { V = rest_; }
  Statistics statistics() const override { return {{"examples", static_cast<double>(examples_)}}; }

 private:
  Counts& counts_;
  Eigen::MatrixXd rest_;
  std::size_t examples_ = 0;
};

struct Fixture {
  Counts counts;
  Registry registry;
  std::shared_ptr<Workbench> bench;

  Fixture() {
    SyntheticCharacter tube = makeTube();
    const Eigen::VectorXi handles = tube.handles;
    // Two examples (the rest shape in the rest pose), for leave-one-out.
    for (int j = 0; j < 2; ++j)
      tube.character.examples.push_back(
          {"eg" + std::to_string(j), tube.character.mesh.V, PoseParameters::rest(tube.character.skeleton.boneCount())});
    for (const char* name : {"cylinder", "other"}) {
      HandleSelectorInfo selector;
      selector.name = name;
      selector.parameters = {ParameterSpec::number("scale", 1.0, 0.0, 10.0, "distinguishes methods")};
      selector.create = [this, handles](const ParameterSet&) {
        return std::make_unique<CountingSelector>(counts, handles);
      };
      registry.add(selector);
    }
    HandleSelectorInfo wrong;  // returns one entry too many
    wrong.name = "wrong-size";
    wrong.create = [this, handles](const ParameterSet&) {
      Eigen::VectorXi longer = Eigen::VectorXi::Constant(handles.size() + 1, -1);
      return std::make_unique<CountingSelector>(counts, longer);
    };
    registry.add(wrong);
    WeightSolverInfo harmonic;
    harmonic.name = kDefaultWeightSolver;
    harmonic.parameters = {ParameterSpec::integer("order", 1, 1, 3, "distinguishes methods")};
    harmonic.create = [this](const ParameterSet&) { return std::make_unique<CountingSolver>(counts); };
    registry.add(harmonic);
    WeightSolverInfo own;
    own.name = "file";
    own.capabilities.usesCharacterWeights = true;
    own.create = [this](const ParameterSet&) { return std::make_unique<CountingSolver>(counts); };
    registry.add(own);
    for (const char* name : {kDefaultDeformer, "dqs"}) {
      DeformerInfo deformer;
      deformer.name = name;
      deformer.create = [this](const ParameterSet&) { return std::make_unique<CountingDeformer>(counts); };
      registry.add(deformer);
    }
    bench = Workbench::create(registry, std::make_shared<const Character>(std::move(tube.character)));
  }
};

TEST(Workbench, ResolveFillsTheDefaultsAndKeepsHandlesOutOfSolversThatUseTheCharactersWeights) {
  Fixture f;
  const MethodSet defaults = f.bench->resolve({});
  // The tube has no handles.dmat: cylinder, then the default solver and deformer.
  EXPECT_EQ(defaults.handles.name, "cylinder");
  EXPECT_EQ(defaults.solver.name, kDefaultWeightSolver);
  EXPECT_EQ(defaults.deformer.name, kDefaultDeformer);
  const MethodSet own = f.bench->resolve({{}, {"file", {}}, {}});
  EXPECT_TRUE(own.handles.name.empty()) << "a solver using the character's weights gets no handles";
  EXPECT_EQ(f.bench->resolve({{"other", {}}, {"file", {}}, {}}).handles.name, "other") << "named handles are kept";
  EXPECT_THROW(f.bench->resolve({{"", {"scale=2"}}, {"file", {}}, {}}), Error) << "handle parameters without handles";
  EXPECT_THROW(f.bench->resolve({{}, {"nonexistent", {}}, {}}), Error);
  EXPECT_THROW(f.bench->resolve({{}, {}, {kDefaultDeformer, {"unknown=1"}}}), Error);
  EXPECT_EQ(f.counts.selections + f.counts.solves + f.counts.binds, 0) << "resolve does no work";
}

TEST(Workbench, MethodKeysNameEveryParameterSoEqualChoicesShareOneEntry) {
  Fixture f;
  EXPECT_EQ(methodKey(f.registry, "handle selector", {"cylinder", {}}), "cylinder(scale=1)");
  EXPECT_EQ(methodKey(f.registry, "handle selector", {"cylinder", {"scale=1.0"}}),
            methodKey(f.registry, "handle selector", {"cylinder", {}}));
  EXPECT_NE(methodKey(f.registry, "handle selector", {"cylinder", {"scale=1.0000000000000002"}}),
            methodKey(f.registry, "handle selector", {"cylinder", {}}))
      << "numbers are compared exactly, not at 6 digits";
}

TEST(Workbench, SessionsShareTheCharacterAndComputeEachStepOnce) {
  Fixture f;
  auto lbs = f.bench->session({});
  auto dqs = f.bench->session({{}, {}, {"dqs", {}}});
  EXPECT_EQ(&lbs->character(), &f.bench->character()) << "no copy of the character";
  EXPECT_EQ(&dqs->character(), &f.bench->character());
  EXPECT_EQ(f.counts.selections, 1);
  EXPECT_EQ(f.counts.solves, 1);
  EXPECT_EQ(f.counts.binds, 2);
  EXPECT_EQ(&lbs->weights(), &dqs->weights()) << "the weights are shared, not copied";
  EXPECT_FALSE(lbs->weightsResult().reused);
  EXPECT_TRUE(dqs->weightsResult().reused);
  EXPECT_EQ(dqs->weightsResult().milliseconds, lbs->weightsResult().milliseconds);
  EXPECT_EQ(lbs->handlesResult().statistics, (Statistics{{"selected", 1.0}}));
  // Another parameter is another method; the same one written differently is not.
  f.bench->session({{"cylinder", {"scale=1.0"}}, {}, {}});
  EXPECT_EQ(f.counts.selections, 1);
  f.bench->session({{"cylinder", {"scale=2"}}, {}, {}});
  EXPECT_EQ(f.counts.selections, 2);
  EXPECT_EQ(f.counts.solves, 2);
  // Step by step, a session of the workbench goes through the same cache.
  auto steps = f.bench->session();
  steps->selectHandles({});
  steps->solveWeights({});
  EXPECT_EQ(f.counts.selections, 2);
  EXPECT_EQ(f.counts.solves, 2);
  EXPECT_TRUE(steps->weightsResult().reused);
  // Handles a host set itself are not a method: solved here, not cached.
  steps->setHandles(Eigen::VectorXi(lbs->handles()));
  steps->solveWeights({});
  EXPECT_EQ(f.counts.solves, 3);
}

TEST(Workbench, ASolverUsingTheCharactersWeightsGetsNoHandles) {
  Fixture f;
  auto s = f.bench->session({{}, {"file", {}}, {}});
  EXPECT_EQ(f.counts.selections, 0);
  EXPECT_TRUE(s->handlesResult().method.name.empty());
  EXPECT_EQ((s->handles().array() == -1).count(), s->handles().size());
}

TEST(Workbench, ThreadsAskingForTheSameWeightsWaitForOneComputation) {
  Fixture f;
  std::vector<std::thread> threads;
  std::vector<std::unique_ptr<Session>> sessions(6);
  for (std::size_t t = 0; t < sessions.size(); ++t)
    threads.emplace_back([&, t] { sessions[t] = f.bench->session({{}, {}, {t % 2 ? "dqs" : kDefaultDeformer, {}}}); });
  for (auto& t : threads) t.join();
  EXPECT_EQ(f.counts.selections, 1);
  EXPECT_EQ(f.counts.solves, 1);
  EXPECT_EQ(f.counts.binds, 6);
  for (const auto& s : sessions) EXPECT_EQ(&s->weights(), &sessions[0]->weights());
}

TEST(Workbench, ACancelledSolveIsNotCachedAndReusedWeightsHonourCancellation) {
  Fixture f;
  const ProgressCallback cancel = [](double, std::string_view) { return false; };
  EXPECT_THROW(f.bench->weights({"cylinder", {}}, {kDefaultWeightSolver, {}}, cancel), Cancelled);
  const WeightsResult first = f.bench->weights({"cylinder", {}}, {kDefaultWeightSolver, {}});
  EXPECT_FALSE(first.reused) << "the cancelled solve left nothing behind";
  EXPECT_EQ(f.counts.solves, 2);
  EXPECT_THROW(f.bench->weights({"cylinder", {}}, {kDefaultWeightSolver, {}}, cancel), Cancelled);
  EXPECT_EQ(f.counts.solves, 2) << "no new solve for cached weights";
}

TEST(Workbench, WrongHandlesAreRefusedWhereTheyAreMadeAndNeverReachASolver) {
  Fixture f;
  EXPECT_THROW(f.bench->handles({"wrong-size", {}}), Error);
  // The path evaluate takes: weights straight from the workbench, no session in between.
  try {
    f.bench->weights({"wrong-size", {}}, {kDefaultWeightSolver, {}});
    ADD_FAILURE() << "wrong-sized handles reached the solver";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("handles: expected"), std::string::npos) << e.what();
  }
  EXPECT_EQ(f.counts.solves, 0);
}

TEST(Workbench, LeaveOneOutBindsWithoutTheExampleAndRestoresThem) {
  Fixture f;
  auto s = f.bench->weightedSession({});
  s->leaveOutExample(0);
  s->bindDeformer({});
  EXPECT_EQ(s->deformer().statistics(), (Statistics{{"examples", 1.0}}));
  s->leaveOutExample(-1);
  EXPECT_FALSE(s->hasDeformer()) << "changing the examples unbinds";
  s->bindDeformer({});
  EXPECT_EQ(s->deformer().statistics(), (Statistics{{"examples", 2.0}}));
  EXPECT_THROW(s->leaveOutExample(2), Error);
  EXPECT_EQ(f.bench->character().examples.size(), 2u) << "the shared character is untouched";
}

}  // namespace
}  // namespace skinning
