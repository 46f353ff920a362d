// The harness's own cost: 4 deformers (lbs, dqs, perface, context) x 42 stress
// poses (2 joints, 11 twist + 10 bend steps) on context-aware, one worker.
// Counters: the time of the whole evaluation against the sum of the deform
// times it measured (the bound: metrics must not dominate, ratio < 10),
// and that sum itself. Weights are solved once, outside the timing. The crossing
// count (Plan::selfIntersections, CGAL) is left out there and measured alone:
//   BM_SelfIntersectingFaces/<dataset>   one count on the rest mesh
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "evaluation.h"
#include "skinning/character.h"
#include "skinning/error.h"
#include "skinning/experiment_file.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/self_intersections.h"

namespace {

using namespace skinning;

void BM_EvaluateStressGrid(benchmark::State& state) {
  const char* env = std::getenv("SKINNING_SHARED_DATA");
  const std::filesystem::path dir =
      std::filesystem::path(env && *env ? env : SKINNING_SHARED_DATA_DIR) / "context-aware";
  if (!std::filesystem::exists(dir / "rest.obj")) return state.SkipWithError("context-aware not found");
  setWarningSink([](const std::string&) {});
  static PluginManager plugins;
  if (plugins.libraries().empty()) plugins.loadDefaultPaths();
  evaluation::Plan plan;
  plan.characters = {dir.string()};
  plan.methods = methodsForDeformers({}, {{"lbs", {}}, {"dqs", {}}, {"perface", {}}, {"context", {}}});
  plan.poseSets = {"stress"};
  plan.stressBones = {5, 9};
  plan.stressSteps = 11;
  plan.workers = 1;
  plan.selfIntersections = false;  // measured alone below
  double deformMs = 0, bindMs = 0, totalMs = 0;
  std::size_t poses = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const auto rows = evaluation::run(plugins.registry(), plan);
    totalMs = millisecondsSince(start);
    deformMs = bindMs = 0;
    std::set<std::string> bound;
    for (const auto& r : rows) {
      deformMs += r.deformMs;
      if (bound.insert(r.deformer).second) bindMs += r.bindMs;
    }
    poses = rows.size();
  }
  state.counters["poses"] = static_cast<double>(poses);
  state.counters["deform_ms_sum"] = deformMs;
  state.counters["bind_ms_sum"] = bindMs;
  // Everything but preparing the character (weights) and binding, over the deforms.
  state.counters["evaluation_over_deform"] = deformMs > 0 ? (totalMs - bindMs) / deformMs : 0;
}
BENCHMARK(BM_EvaluateStressGrid)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3);

void BM_SelfIntersectingFaces(benchmark::State& state, const std::string& dataset) {
  const char* env = std::getenv("SKINNING_SHARED_DATA");
  const std::filesystem::path dir = std::filesystem::path(env && *env ? env : SKINNING_SHARED_DATA_DIR) / dataset;
  if (!std::filesystem::exists(dir / "rest.obj")) return state.SkipWithError((dataset + " not found").c_str());
  const Character c = Character::load(dir);
  int faces = 0;
  for (auto _ : state) benchmark::DoNotOptimize(faces = selfIntersectingFaces(c.mesh.V, c.mesh.F));
  state.counters["triangles"] = static_cast<double>(c.mesh.F.rows());
  state.counters["crossing"] = faces;
}
BENCHMARK_CAPTURE(BM_SelfIntersectingFaces, hand, std::string("hand"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SelfIntersectingFaces, context_aware, std::string("context-aware"))->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
