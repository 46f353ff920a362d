// Test plugin `skinning_plugin_faulty.so`: one method of each kind that fails on
// demand, so the host tests (CLI, viewer, demo) can check that no fault of a
// plugin crashes them. Built into a test-only folder (test-plugins/faulty), never
// bin/plugins, so the real tools load it only when SKINNING_PLUGIN_PATH names it.
//
// Every method takes `fault`:
//   error      throws skinning::Error
//   std        throws std::runtime_error
//   custom     throws an exception type defined here (vtable in this library)
//   int        throws an int (not a std::exception)
//   bad_alloc  throws std::bad_alloc
//   nan        returns NaN values          (weight solver, deformer)
//   wrong-size returns the wrong row count (all kinds)
//   slow       works, after 1.2 s of reported progress (weight solver, deformer bind)
//   none       works (a trivial but valid result)
// The deformer's `stage` says where it fails: bind or deform.
#include <chrono>
#include <limits>
#include <new>
#include <stdexcept>
#include <thread>

#include "skinning/plugin/registry.h"

namespace {

using namespace skinning;

class FaultyPluginException : public std::exception {
 public:
  explicit FaultyPluginException(std::string message) : message_(std::move(message)) {}
  const char* what() const noexcept override { return message_.c_str(); }

 private:
  std::string message_;
};

void raise(const std::string& fault, const std::string& where) {
  const std::string message = "faulty plugin: fault '" + fault + "' in " + where;
  if (fault == "error") throw Error(message);
  if (fault == "std") throw std::runtime_error(message);
  if (fault == "custom") throw FaultyPluginException(message);
  if (fault == "int") throw 42;
  if (fault == "bad_alloc") throw std::bad_alloc();
}

const std::vector<std::string> kFaults = {"error", "std",        "custom", "int", "bad_alloc",
                                          "nan",   "wrong-size", "slow",   "none"};

// Takes 1.2 s, reporting progress every 0.1 s like a long factorization would.
void workSlowly(const ProgressCallback& progress) {
  for (int i = 0; i < 12; ++i) {
    if (progress && !progress(i / 12.0, "slow test stage")) throw Cancelled();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

ParameterSpec faultParameter() {
  return ParameterSpec::choice("fault", "error", kFaults, "how the method fails (none: it works)");
}

class FaultySelector : public HandleSelector {
 public:
  explicit FaultySelector(std::string fault) : fault_(std::move(fault)) {}
  Eigen::VectorXi select(const Character& c) override {
    raise(fault_, "select");
    // Vertex i < K is a handle of bone i, like a minimal valid selection.
    Eigen::VectorXi H = Eigen::VectorXi::Constant(c.mesh.vertexCount() + (fault_ == "wrong-size" ? 1 : 0), -1);
    for (int k = 0; k < c.skeleton.boneCount() && k < H.size(); ++k) H(k) = k;
    return H;
  }

 private:
  std::string fault_;
};

class FaultySolver : public WeightSolver {
 public:
  explicit FaultySolver(std::string fault) : fault_(std::move(fault)) {}
  Eigen::MatrixXd solve(const Character& c, const Eigen::VectorXi&, const ProgressCallback& progress) override {
    raise(fault_, "solve");
    if (fault_ == "slow") workSlowly(progress);
    const int K = c.skeleton.boneCount();
    Eigen::MatrixXd W = Eigen::MatrixXd::Constant(c.mesh.vertexCount() - (fault_ == "wrong-size" ? 1 : 0), K, 1.0 / K);
    if (fault_ == "nan" && W.size() > 0) W(0, 0) = std::numeric_limits<double>::quiet_NaN();
    return W;
  }

 private:
  std::string fault_;
};

class FaultyDeformer : public Deformer {
 public:
  FaultyDeformer(std::string fault, std::string stage) : fault_(std::move(fault)), stage_(std::move(stage)) {}
  void bind(const BindInput& input, const ProgressCallback& progress) override {
    if (stage_ == "bind") raise(fault_, "bind");
    if (fault_ == "slow") workSlowly(progress);
    rest_ = input.rest.V;
  }
  void deform(const SkeletonPose&, Eigen::MatrixXd& V) override {
    V = rest_;
    if (stage_ != "deform") return;
    raise(fault_, "deform");
    if (fault_ == "nan" && V.rows() > 0) V(V.rows() - 1, 1) = std::numeric_limits<double>::quiet_NaN();
    if (fault_ == "wrong-size") V.conservativeResize(V.rows() / 2, 3);
  }

 private:
  std::string fault_, stage_;
  Eigen::MatrixXd rest_;
};

void registerPlugins(Registry& registry) {
  HandleSelectorInfo selector;
  selector.name = "faulty";
  selector.description = "Test: a handle selector that fails on demand";
  selector.parameters = {faultParameter()};
  selector.create = [](const ParameterSet& p) { return std::make_unique<FaultySelector>(p.text("fault")); };
  registry.add(std::move(selector));

  WeightSolverInfo solver;
  solver.name = "faulty";
  solver.description = "Test: a weight solver that fails on demand";
  solver.parameters = {faultParameter()};
  solver.create = [](const ParameterSet& p) { return std::make_unique<FaultySolver>(p.text("fault")); };
  registry.add(std::move(solver));

  DeformerInfo deformer;
  deformer.name = "faulty";
  deformer.description = "Test: a deformer that fails on demand";
  deformer.parameters = {faultParameter(),
                         ParameterSpec::choice("stage", "bind", {"bind", "deform"}, "where the fault happens")};
  deformer.create = [](const ParameterSet& p) {
    return std::make_unique<FaultyDeformer>(p.text("fault"), p.text("stage"));
  };
  registry.add(std::move(deformer));
}

}  // namespace

SKINNING_PLUGIN(registerPlugins)
