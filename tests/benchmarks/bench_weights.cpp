// Benchmarks of handle selection and harmonic weights on the reference datasets
// (single thread). Run with --benchmark_repetitions=5 and read the medians.
//
//   BM_HarmonicWeights/<dataset>   loaded mesh + reference handles -> final weights;
//                                  counters split the time into Laplacian assembly,
//                                  factorization and solve (ms per solve)
//   BM_GeometricSelector/<dataset> BM_CylinderSelector/<dataset>   handle selection
//
// Datasets come from SKINNING_SHARED_DATA or the folder configured at build time;
// a missing dataset is reported as a skipped benchmark.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

#include "biharmonic_weight_solver.h"
#include "bounded_biharmonic_weights.h"
#include "cylinder_handle_selector.h"
#include "geometric_handle_selector.h"
#include "harmonic_weight_solver.h"
#include "heat_weight_solver.h"

namespace {

using namespace skinning;

const Character* loadDataset(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Character>> cache;
  auto& slot = cache[name];
  if (!slot) {
    const char* env = std::getenv("SKINNING_SHARED_DATA");
    const std::filesystem::path dir = std::filesystem::path(env && *env ? env : SKINNING_SHARED_DATA_DIR) / name;
    if (!std::filesystem::exists(dir / "rest.obj")) return nullptr;
    slot = std::make_unique<Character>(Character::load(dir));
  }
  return slot.get();
}

void BM_HarmonicWeights(benchmark::State& state, const std::string& dataset) {
  const Character* character = loadDataset(dataset);
  if (!character) return state.SkipWithError(("dataset " + dataset + " not found").c_str());
  const Eigen::VectorXi handles =
      loadHandles(character->handlesPath(), character->mesh.vertexCount(), character->skeleton.boneCount());
  const WarningSink quiet = setWarningSink([](const std::string&) {});
  plugins::HarmonicWeightSolver solver;
  double laplacian = 0, factor = 0, solve = 0;
  for (auto _ : state) {
    Eigen::MatrixXd W = solver.solve(*character, handles);
    benchmark::DoNotOptimize(W.data());
    laplacian += solver.report().laplacianMs;
    factor += solver.report().factorMs;
    solve += solver.report().solveMs;
  }
  setWarningSink(quiet);
  state.counters["laplacian_ms"] = benchmark::Counter(laplacian, benchmark::Counter::kAvgIterations);
  state.counters["factor_ms"] = benchmark::Counter(factor, benchmark::Counter::kAvgIterations);
  state.counters["solve_ms"] = benchmark::Counter(solve, benchmark::Counter::kAvgIterations);
  state.counters["vertices"] = double(character->mesh.vertexCount());
  state.counters["bones"] = double(character->skeleton.boneCount());
}

template <class Selector>
void BM_Selector(benchmark::State& state, const std::string& dataset) {
  const Character* character = loadDataset(dataset);
  if (!character) return state.SkipWithError(("dataset " + dataset + " not found").c_str());
  const WarningSink quiet = setWarningSink([](const std::string&) {});
  Selector selector;
  for (auto _ : state) {
    Eigen::VectorXi H = selector.select(*character);
    benchmark::DoNotOptimize(H.data());
  }
  setWarningSink(quiet);
  state.counters["vertices"] = double(character->mesh.vertexCount());
}

void BM_GeometricSelector(benchmark::State& state, const std::string& dataset) {
  BM_Selector<plugins::GeometricHandleSelector>(state, dataset);
}
void BM_CylinderSelector(benchmark::State& state, const std::string& dataset) {
  BM_Selector<plugins::CylinderHandleSelector>(state, dataset);
}

// The baselines beside harmonic: one solve() of a weight solver plugin with the
// reference handles, its total and the statistics that explain it.
void BM_WeightSolver(benchmark::State& state, const std::string& dataset, const WeightSolverInfo& info,
                     std::vector<std::string> parameters) {
  const Character* character = loadDataset(dataset);
  if (!character) return state.SkipWithError(("dataset " + dataset + " not found").c_str());
  const Eigen::VectorXi handles =
      loadHandles(character->handlesPath(), character->mesh.vertexCount(), character->skeleton.boneCount());
  const WarningSink quiet = setWarningSink([](const std::string&) {});
  ParameterSet p = info.defaults();
  for (const auto& a : parameters) p.assign(a);
  auto solver = info.create(p);
  for (auto _ : state) {
    Eigen::MatrixXd W = solver->solve(*character, handles);
    benchmark::DoNotOptimize(W.data());
  }
  setWarningSink(quiet);
  for (const char* name : {"iterations", "unknowns", "visibility ms", "factor ms"})
    if (const auto v = findStatistic(solver->statistics(), name)) state.counters[name] = *v;
  state.counters["vertices"] = double(character->mesh.vertexCount());
}

const bool registered = [] {
  struct Entry {
    std::string label;
    WeightSolverInfo info;
    std::vector<std::string> parameters;
  };
  const std::vector<Entry> solvers = {{"biharmonic", plugins::BiharmonicWeightSolver::info(), {}},
                                      {"biharmonic(order=3)", plugins::BiharmonicWeightSolver::info(), {"order=3"}},
                                      {"bbw", plugins::BoundedBiharmonicWeights::info(), {}},
                                      {"heat", plugins::HeatWeightSolver::info(), {}}};
  for (const std::string dataset : {"hand", "context-aware", "doozy"})
    for (const Entry& e : solvers)
      benchmark::RegisterBenchmark(("BM_WeightSolver/" + dataset + "/" + e.label).c_str(), BM_WeightSolver, dataset,
                                   e.info, e.parameters)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(e.label == "bbw" ? 1 : 3);
  return true;
}();

}  // namespace

BENCHMARK_CAPTURE(BM_HarmonicWeights, context_aware, std::string("context-aware"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_HarmonicWeights, doozy, std::string("doozy"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GeometricSelector, context_aware, std::string("context-aware"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GeometricSelector, doozy, std::string("doozy"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CylinderSelector, context_aware, std::string("context-aware"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CylinderSelector, doozy, std::string("doozy"))->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
