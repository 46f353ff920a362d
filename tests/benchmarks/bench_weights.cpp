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

#include "cylinder_handle_selector.h"
#include "geometric_handle_selector.h"
#include "harmonic_weight_solver.h"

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

}  // namespace

BENCHMARK_CAPTURE(BM_HarmonicWeights, context_aware, std::string("context-aware"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_HarmonicWeights, doozy, std::string("doozy"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GeometricSelector, context_aware, std::string("context-aware"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GeometricSelector, doozy, std::string("doozy"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CylinderSelector, context_aware, std::string("context-aware"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CylinderSelector, doozy, std::string("doozy"))->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
