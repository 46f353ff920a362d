// Test plugin `skinning_plugin_test_good.so`: a well-formed library with one
// method of each kind, used by test_plugin_loading.cpp. Built into a test-only
// directory so the real tools never load it.
#include "skinning/plugin/registry.h"

namespace {

using namespace skinning;

// Every vertex is a handle of the bone named by the parameter `bone`.
class ConstantSelector : public HandleSelector {
 public:
  explicit ConstantSelector(int bone) : bone_(bone) {}
  Eigen::VectorXi select(const Character& character) override {
    if (bone_ >= character.skeleton.boneCount()) throw Error("test_constant: no bone " + std::to_string(bone_));
    return Eigen::VectorXi::Constant(character.mesh.vertexCount(), bone_);
  }

 private:
  int bone_;
};

// All weight on bone 0.
class FirstBoneSolver : public WeightSolver {
 public:
  Eigen::MatrixXd solve(const Character& character, const Eigen::VectorXi&, const ProgressCallback& progress) override {
    if (progress && !progress(0.5, "solve")) throw Cancelled();
    Eigen::MatrixXd W = Eigen::MatrixXd::Zero(character.mesh.vertexCount(), character.skeleton.boneCount());
    W.col(0).setOnes();
    return W;
  }
};

// Returns the rest mesh, whatever the pose.
class RestDeformer : public Deformer {
 public:
  void bind(const BindInput& input, const ProgressCallback&) override { rest_ = input.rest.V; }
  void deform(const SkeletonPose&, Eigen::MatrixXd& V) override { V = rest_; }

 private:
  Eigen::MatrixXd rest_;
};

void registerPlugins(Registry& registry) {
  HandleSelectorInfo selector;
  selector.name = "test_constant";
  selector.description = "Test: every vertex is a handle of one bone";
  selector.parameters = {ParameterSpec::integer("bone", 0, 0, 1000, "the bone")};
  selector.create = [](const ParameterSet& p) {
    return std::make_unique<ConstantSelector>(static_cast<int>(p.integer("bone")));
  };
  registry.add(std::move(selector));

  WeightSolverInfo solver;
  solver.name = "test_first_bone";
  solver.description = "Test: all weight on bone 0";
  solver.create = [](const ParameterSet&) { return std::make_unique<FirstBoneSolver>(); };
  registry.add(std::move(solver));

  DeformerInfo deformer;
  deformer.name = "test_rest";
  deformer.description = "Test: always the rest mesh";
  deformer.capabilities.needsExamples = true;
  deformer.create = [](const ParameterSet&) { return std::make_unique<RestDeformer>(); };
  registry.add(std::move(deformer));
}

}  // namespace

SKINNING_PLUGIN(registerPlugins)
