// Benchmarks of the deformers on the reference datasets. The kernels use every
// core; pin the program to one (taskset -c 0) for single-thread numbers. Run with
// --benchmark_repetitions=5 --benchmark_report_aggregates_only=true and read the
// medians (the machines are shared and noisy).
//
//   BM_Deform/<dataset>/<method>  one deform() of a bound deformer (bind is done
//                                 once, outside the timing loop), milliseconds;
//                                 the (precision=float32) methods time
//                                 deformFloat() into a float buffer
//   BM_Bind/<dataset>/<method>    one bind() (sparse weights, factorization,
//                                 example unposing), milliseconds
//
// Weights: harmonic weights from the reference handles, solved once per dataset.
// They are sparse by nature (a free region only sees the handles around it: about
// 2 influences per vertex on context-aware). The "[dense W]" variants blend them
// with 1% of uniform weight, so every vertex has all K influences: the worst case,
// comparable to skinning with a dense #V x K weight matrix.
// The pose: the middle reference frame of the dataset's animation. Counters carry
// a few of the deformer's statistics (stitching residual, influences per vertex).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "context_aware_deformer.h"
#include "delta_mush.h"
#include "direct_delta_mush.h"
#include "dual_quaternion_skinning.h"
#include "harmonic_weight_solver.h"
#include "linear_blend_skinning.h"
#include "optimized_centers.h"
#include "per_face_skinning.h"
#include "weight_blended_skinning.h"

namespace {

using namespace skinning;

struct Prepared {
  Character character;
  Eigen::VectorXi handles;
  Eigen::MatrixXd weights, denseWeights;
  SkeletonPose pose;
};

const Prepared* prepare(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Prepared>> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second.get();
  const char* env = std::getenv("SKINNING_SHARED_DATA");
  const std::filesystem::path dir = std::filesystem::path(env && *env ? env : SKINNING_SHARED_DATA_DIR) / name;
  std::unique_ptr<Prepared> p;
  if (std::filesystem::exists(dir / "rest.obj")) {
    const WarningSink previous = setWarningSink([](const std::string&) {});
    p = std::make_unique<Prepared>();
    p->character = Character::load(dir);
    const Character& c = p->character;
    p->handles = loadHandles(c.handlesPath(), c.mesh.vertexCount(), c.skeleton.boneCount());
    plugins::HarmonicWeightSolver solver;
    p->weights = solver.solve(c, p->handles);
    p->denseWeights = (0.99 * p->weights).array() + 0.01 / c.skeleton.boneCount();
    const PoseParameters frame =
        c.animation ? c.animation->frame(c.animation->frameCount() / 2) : PoseParameters::rest(c.skeleton.boneCount());
    p->pose = forwardKinematics(c.skeleton, frame);
    setWarningSink(previous);
  }
  return (cache[name] = std::move(p)).get();
}

struct Method {
  std::string label;
  const DeformerInfo info;
  std::vector<std::string> parameters;
  bool dense = false;  // bind with the dense weights
  // Time deformFloat into a #V x 3 float buffer (the float32 kernels' own output,
  // as the CLI's float32 .npy and Python's dtype=float32 use it), not deform().
  bool floatOutput = false;
};

const std::vector<Method>& methods() {
  static const std::vector<Method> all = {
      {"lbs", plugins::LinearBlendSkinning::info(), {}},
      {"lbs(max-influences=8)", plugins::LinearBlendSkinning::info(), {"max-influences=8"}},
      {"lbs[dense W]", plugins::LinearBlendSkinning::info(), {}, true},
      {"lbs(max-influences=8)[dense W]", plugins::LinearBlendSkinning::info(), {"max-influences=8"}, true},
      {"lbs(precision=float32)", plugins::LinearBlendSkinning::info(), {"precision=float32"}, false, true},
      {"dqs", plugins::DualQuaternionSkinning::info(), {}},
      {"dqs(precision=float32)", plugins::DualQuaternionSkinning::info(), {"precision=float32"}, false, true},
      {"dqs[dense W]", plugins::DualQuaternionSkinning::info(), {}, true},
      {"perface", plugins::PerFaceSkinning::info(), {}},
      {"context(vertex)", plugins::ContextAwareDeformer::info(), {"mode=vertex"}},
      {"context(face-linear)", plugins::ContextAwareDeformer::info(), {"mode=face-linear"}},
      {"context(face-polar)", plugins::ContextAwareDeformer::info(), {"mode=face-polar"}},
      // The baselines of issue 12.
      {"cor", plugins::OptimizedCentersOfRotation::info(), {}},
      {"blend", plugins::WeightBlendedSkinning::info(), {}},
      {"deltamush", plugins::DeltaMush::info(), {}},
      {"deltamush(iterations=5)", plugins::DeltaMush::info(), {"iterations=5"}},
      {"ddm", plugins::DirectDeltaMush::info(), {}},
  };
  return all;
}

std::unique_ptr<Deformer> create(const Method& m) {
  ParameterSet p = m.info.defaults();
  for (const auto& a : m.parameters) p.assign(a);
  return m.info.create(p);
}

double statistic(const Statistics& statistics, const std::string& name) {
  for (const auto& [key, value] : statistics)
    if (key == name) return value;
  return -1.0;
}

// The prepared dataset, or nullptr after marking the benchmark skipped (dataset
// absent, or no examples for a method that needs them).
const Prepared* usable(benchmark::State& state, const std::string& dataset, const Method& method) {
  const Prepared* p = prepare(dataset);
  if (!p) {
    state.SkipWithError(("dataset " + dataset + " not found").c_str());
    return nullptr;
  }
  if (method.info.capabilities.needsExamples && p->character.examples.empty()) {
    state.SkipWithError("no example shapes in this dataset");
    return nullptr;
  }
  return p;
}

BindInput bindInput(const Prepared& p, const Method& method) {
  const Character& c = p.character;
  return {c.mesh, c.skeleton, method.dense ? p.denseWeights : p.weights, p.handles, c.examples};
}

void BM_Deform(benchmark::State& state, const std::string& dataset, const Method& method) {
  const Prepared* p = usable(state, dataset, method);
  if (!p) return;
  const WarningSink previous = setWarningSink([](const std::string&) {});
  auto deformer = create(method);
  deformer->bind(bindInput(*p, method));
  setWarningSink(previous);
  Eigen::MatrixXd V;
  PositionsF F(p->character.mesh.vertexCount(), 3);
  if (method.floatOutput)
    deformer->deformFloat(p->pose, F);  // warm-up
  else
    deformer->deform(p->pose, V);  // warm-up, sizes V
  for (auto _ : state) {
    if (method.floatOutput)
      deformer->deformFloat(p->pose, F);
    else
      deformer->deform(p->pose, V);
    benchmark::DoNotOptimize(V.data());
    benchmark::DoNotOptimize(F.data());
    benchmark::ClobberMemory();
  }
  const Statistics s = deformer->statistics();
  if (const double r = statistic(s, "stitching residual"); r >= 0) state.counters["residual"] = r;
  if (const double r = statistic(s, "influences per vertex"); r >= 0) state.counters["nnz/v"] = r;
}

void BM_Bind(benchmark::State& state, const std::string& dataset, const Method& method) {
  const Prepared* p = usable(state, dataset, method);
  if (!p) return;
  const WarningSink previous = setWarningSink([](const std::string&) {});
  for (auto _ : state) {
    auto deformer = create(method);
    deformer->bind(bindInput(*p, method));
    benchmark::DoNotOptimize(deformer.get());
  }
  setWarningSink(previous);
}

// The datasets: context-aware and doozy, or the comma-separated folder names in
// SKINNING_BENCH_DATASETS (under the data folder, e.g. the other course characters
// or subdivided ones; tools/peer_compare.sh uses it).
std::vector<std::string> datasets() {
  const char* env = std::getenv("SKINNING_BENCH_DATASETS");
  if (!env || !*env) return {"context-aware", "doozy"};
  std::vector<std::string> names;
  std::string list = env;
  for (std::size_t at = 0; at <= list.size();) {
    const std::size_t comma = std::min(list.find(',', at), list.size());
    if (comma > at) names.push_back(list.substr(at, comma - at));
    at = comma + 1;
  }
  return names;
}

const bool registered = [] {
  for (const std::string& dataset : datasets())
    for (const Method& m : methods()) {
      benchmark::RegisterBenchmark(("BM_Deform/" + dataset + "/" + m.label).c_str(), BM_Deform, dataset, m)
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("BM_Bind/" + dataset + "/" + m.label).c_str(), BM_Bind, dataset, m)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(2);
    }
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
