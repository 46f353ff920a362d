// Film-scale benchmarks (docs/performance.md): context-aware subdivided 0-3
// times by the project's midpoint subdivision (geometry/subdivision.h), so
// 18,453 / 73,806 / 295,218 / 1,180,866 vertices, generated here and never
// stored. Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// (./run bench) and read the medians.
//
//   BM_Stream/threads:T             this machine's memory bandwidth: a STREAM-style
//                                   triad a[i] = b[i] + s c[i] over 3 x 256 MB
//   BM_Frame/<method>/<V>/threads:T one deform() of a bound deformer; counters:
//                                   bytes a frame must stream at least (MB) and the
//                                   time as a multiple of streaming them (x_bound);
//                                   the (precision=float32) methods time deformFloat
//                                   against their halved bytes and report err/diag,
//                                   their largest error against float64 over the
//                                   bounding-box diagonal
//   BM_Bind/<method>/<V>            one bind(); "mem B/v": heap bytes the bound
//                                   deformer holds, per vertex
//                                   (perface: "analysis_ms", "factor_ms", "nd_tried"
//                                   of its sparse factorization). libigl's side of
//                                   the binds is measured by its own code, with
//                                   ../shared/peer (tools/peer_compare.sh)
//   BM_Harmonic/<V>                 harmonic weights from the subdivided handles
//   BM_ReadObj, BM_WriteObj, BM_WriteNpy, BM_WriteDmatBinary /<V>: the I/O of one frame
//
// Weights: harmonic, solved once per level (timed in BM_Harmonic). The pose: the
// middle reference frame of the animation.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <unistd.h>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include "context_aware_deformer.h"
#include "dual_quaternion_skinning.h"
#include "harmonic_weight_solver.h"
#include "linear_blend_skinning.h"
#include "per_face_skinning.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/geometry/subdivision.h"
#include "skinning/huge_pages.h"
#include "skinning/io/dmat.h"
#include "skinning/io/npy.h"
#include "skinning/io/obj.h"
#include "skinning/parallel.h"

namespace {

using namespace skinning;

struct Level {
  Character character;
  Eigen::VectorXi handles;
  Eigen::MatrixXd weights;
  SkeletonPose pose;
  SparseWeights sparse;  // for the byte counts
};

std::filesystem::path dataset(const std::string& name) {
  const char* env = std::getenv("SKINNING_SHARED_DATA");
  return std::filesystem::path(env && *env ? env : SKINNING_SHARED_DATA_DIR) / name;
}

// Subdivision levels 0-3 of context-aware; -1 stands for the hand (level 0), the
// other course mesh the bind comparison with libigl uses.
const Level* level(int subdivisions) {
  static std::map<int, std::unique_ptr<Level>> cache;
  auto it = cache.find(subdivisions);
  if (it != cache.end()) return it->second.get();
  std::unique_ptr<Level> l;
  const std::filesystem::path dir = dataset(subdivisions < 0 ? "hand" : "context-aware");
  if (std::filesystem::exists(dir / "rest.obj")) {
    const WarningSink previous = setWarningSink([](const std::string&) {});
    l = std::make_unique<Level>();
    const Character base = Character::load(dir);
    l->handles = loadHandles(base.handlesPath(), base.mesh.vertexCount(), base.skeleton.boneCount());
    l->character = subdivideCharacter(base, std::max(0, subdivisions), &l->handles);
    const Character& c = l->character;
    l->weights = plugins::HarmonicWeightSolver().solve(c, l->handles);
    l->pose = forwardKinematics(c.skeleton, c.animation->frame(c.animation->frameCount() / 2));
    l->sparse = SparseWeights::fromDense(l->weights);
    setWarningSink(previous);
  }
  return (cache[subdivisions] = std::move(l)).get();
}

const Level* usable(benchmark::State& state, int subdivisions) {
  const Level* l = level(subdivisions);
  if (!l) state.SkipWithError("dataset not found");
  return l;
}

// Restores the default thread count when a benchmark ends.
struct Threads {
  explicit Threads(int n) { setThreadCount(n); }
  ~Threads() { setThreadCount(0); }
};

// ---- memory bandwidth --------------------------------------------------------

// Best triad bandwidth in bytes per second over a few passes, with every thread.
double triadBandwidth(int threads) {
  static std::map<int, double> measured;
  if (auto it = measured.find(threads); it != measured.end()) return it->second;
  const std::int64_t n = 32 << 20;  // 32 Mi doubles: 256 MB per array, far beyond any cache
  std::vector<double> a(n), b(n, 1.0), c(n, 2.0);
  Threads t(threads);
  double best = 0;
  for (int pass = 0; pass < 5; ++pass) {
    const auto start = std::chrono::steady_clock::now();
    parallelFor(n, 1 << 16, [&](std::int64_t i0, std::int64_t i1) {
      for (std::int64_t i = i0; i < i1; ++i) a[i] = b[i] + 3.0 * c[i];
    });
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best = std::max(best, 3.0 * 8.0 * static_cast<double>(n) / s);
  }
  benchmark::DoNotOptimize(a.data());
  return measured[threads] = best;
}

void BM_Stream(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  double bandwidth = 0;
  for (auto _ : state) bandwidth = triadBandwidth(threads);
  state.counters["GB/s"] = bandwidth / 1e9;
}

// ---- per frame -----------------------------------------------------------------

// The bytes a frame has to move at the least, counted as STREAM counts them
// (each array read or written once): the sparse weights (row starts, bone
// indices, weights), the rest positions, the output; per-face methods add
// their per-face data and, for the stitching, the factor, read twice.
double lbsBytes(const Level& l) {
  const double n = static_cast<double>(l.character.mesh.vertexCount());
  const double nnz = static_cast<double>(l.sparse.nonZeros());
  return 4.0 * n + 12.0 * nnz + 24.0 * n + 24.0 * n;
}
// The same with precision=float32 storage: row starts 4 B/v, bone 4 B + weight
// 4 B per non-zero, rest positions 12 B/v, output 12 B/v: the halved bound.
double lbsBytesFloat(const Level& l) {
  const double n = static_cast<double>(l.character.mesh.vertexCount());
  const double nnz = static_cast<double>(l.sparse.nonZeros());
  return 4.0 * n + 8.0 * nnz + 12.0 * n + 12.0 * n;
}

struct Method {
  std::string label;
  DeformerInfo info;
  std::vector<std::string> parameters;
  // precision=float32: BM_Frame times deformFloat into a float buffer, bounds it
  // by lbsBytesFloat and reports its error against the float64 default.
  bool floatOutput = false;
};

const std::vector<Method>& methods() {
  static const std::vector<Method> all = {
      {"lbs", plugins::LinearBlendSkinning::info(), {}},
      {"dqs", plugins::DualQuaternionSkinning::info(), {}},
      {"perface", plugins::PerFaceSkinning::info(), {}},
      {"context(vertex)", plugins::ContextAwareDeformer::info(), {"mode=vertex"}},
      {"lbs(precision=float32)", plugins::LinearBlendSkinning::info(), {"precision=float32"}, true},
      {"dqs(precision=float32)", plugins::DualQuaternionSkinning::info(), {"precision=float32"}, true},
  };
  return all;
}

std::unique_ptr<Deformer> created(const Method& m) {
  ParameterSet p = m.info.defaults();
  for (const auto& a : m.parameters) p.assign(a);
  return m.info.create(p);
}

void bind(Deformer& deformer, const Level& l) {
  const Character& c = l.character;
  deformer.bind({c.mesh, c.skeleton, l.weights, l.handles, c.examples});
}

std::unique_ptr<Deformer> bound(const Method& m, const Level& l) {
  auto deformer = created(m);
  const WarningSink previous = setWarningSink([](const std::string&) {});
  bind(*deformer, l);
  setWarningSink(previous);
  return deformer;
}

double statistic(const Statistics& statistics, const std::string& name) {
  for (const auto& [key, value] : statistics)
    if (key == name) return value;
  return -1.0;
}

void BM_Frame(benchmark::State& state, const Method& method, int subdivisions) {
  const Level* l = usable(state, subdivisions);
  if (!l) return;
  const int threads = static_cast<int>(state.range(0));
  auto deformer = bound(method, *l);
  Threads t(threads);
  Eigen::MatrixXd V;
  PositionsF F(l->character.mesh.vertexCount(), 3);
  if (method.floatOutput)
    deformer->deformFloat(l->pose, F);  // warm-up
  else
    deformer->deform(l->pose, V);  // warm-up, sizes V
  for (auto _ : state) {
    if (method.floatOutput)
      deformer->deformFloat(l->pose, F);
    else
      deformer->deform(l->pose, V);
    benchmark::DoNotOptimize(V.data());
    benchmark::DoNotOptimize(F.data());
    benchmark::ClobberMemory();
  }
  double bytes = method.floatOutput ? lbsBytesFloat(*l) : lbsBytes(*l);
  if (method.floatOutput) {  // max_i |V32_i - V64_i| / bounding-box diagonal, against the float64 default
    bound(Method{method.label, method.info, {}}, *l)->deform(l->pose, V);
    state.counters["err/diag"] =
        (F.cast<double>() - V).rowwise().norm().maxCoeff() / boundingBoxDiagonal(l->character.mesh.V);
  }
  if (method.label == "context(vertex)")  // + the displacement fields read, the corrected points written and read
    bytes += (static_cast<double>(l->character.examples.size()) + 2.0) * 24.0 *
             static_cast<double>(l->character.mesh.vertexCount());
  if (method.label == "perface") {  // + the factor, twice (forward, backward), 12 bytes per non-zero
    const double lnz = statistic(deformer->statistics(), "factor non-zeros");
    const double m = static_cast<double>(l->character.mesh.faceCount());
    bytes += 2.0 * 12.0 * std::max(0.0, lnz) + m * (12.0 + 32.0 + 72.0 + 72.0) +
             96.0 * static_cast<double>(l->character.mesh.vertexCount());
  }
  state.counters["V"] = static_cast<double>(l->character.mesh.vertexCount());
  state.counters["MB"] = bytes / 1e6;
  // The bound: bytes at the bandwidth the same threads reach in the triad.
  const double boundSeconds = bytes / triadBandwidth(threads);
  // (iterations x bound / wall time, inverted: the wall time per frame over the bound)
  state.counters["x_bound"] =
      benchmark::Counter(boundSeconds, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// ---- binds ---------------------------------------------------------------------

// glibc's heap and mappings in use, and the huge pages CHOLMOD's blocks are mapped on.
std::size_t heapInUse() {
  const struct mallinfo2 info = mallinfo2();
  return info.uordblks + info.hblkhd + hugePageBytesMapped();
}

void BM_Bind(benchmark::State& state, const Method& method, int subdivisions) {
  const Level* l = usable(state, subdivisions);
  if (!l) return;
  double bytes = 0;
  Statistics statistics;
  const WarningSink previous = setWarningSink([](const std::string&) {});
  for (auto _ : state) {
    state.PauseTiming();  // creating the plugin object and mallinfo2 (a heap walk) are not the bind
    auto deformer = created(method);
    const std::size_t before = heapInUse();
    state.ResumeTiming();
    bind(*deformer, *l);
    benchmark::DoNotOptimize(deformer.get());
    state.PauseTiming();
    bytes = static_cast<double>(heapInUse()) - static_cast<double>(before);
    statistics = deformer->statistics();
    deformer.reset();
    state.ResumeTiming();
  }
  setWarningSink(previous);
  state.counters["V"] = static_cast<double>(l->character.mesh.vertexCount());
  state.counters["mem B/v"] = bytes / static_cast<double>(l->character.mesh.vertexCount());
  // The sparse factorization's share (perface): analysis (ordering) and the whole factorization,
  // and whether CHOLMOD also tried a nested-dissection ordering.
  for (const auto& [name, key] : {std::pair{"analysis ms", "analysis_ms"}, std::pair{"factor ms", "factor_ms"},
                                  std::pair{"nested dissection tried", "nd_tried"}})
    if (const auto value = findStatistic(statistics, name)) state.counters[key] = *value;
}

void BM_Harmonic(benchmark::State& state, int subdivisions) {
  const Level* l = usable(state, subdivisions);
  if (!l) return;
  const WarningSink previous = setWarningSink([](const std::string&) {});
  for (auto _ : state) benchmark::DoNotOptimize(plugins::HarmonicWeightSolver().solve(l->character, l->handles).data());
  setWarningSink(previous);
  state.counters["V"] = static_cast<double>(l->character.mesh.vertexCount());
}

// ---- I/O -----------------------------------------------------------------------

std::filesystem::path scratch(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("skinning_bench_" + std::to_string(getpid()) + "_" + name);
}

void BM_ReadObj(benchmark::State& state, int subdivisions) {
  const Level* l = usable(state, subdivisions);
  if (!l) return;
  const auto path = scratch("read.obj");
  io::writeObj(path, l->character.mesh.V, l->character.mesh.F);
  for (auto _ : state) benchmark::DoNotOptimize(io::readObj(path).mesh.V.data());
  state.counters["MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  std::filesystem::remove(path);
}

template <class Write>
void writeBenchmark(benchmark::State& state, int subdivisions, const std::string& name, const Write& write) {
  const Level* l = usable(state, subdivisions);
  if (!l) return;
  const auto path = scratch(name);
  for (auto _ : state) write(path, *l);
  state.counters["MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  std::filesystem::remove(path);
}

const bool registered = [] {
  benchmark::RegisterBenchmark("BM_Stream", BM_Stream)
      ->Arg(1)
      ->Arg(hardwareThreads())
      ->ArgName("threads")
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->Iterations(1);
  const std::vector<std::string> sizes = {"18k", "74k", "295k", "1.18M"};
  for (int s = 0; s <= 3; ++s) {
    const std::string V = sizes[s];
    for (const Method& m : methods()) {
      auto* b = benchmark::RegisterBenchmark(("BM_Frame/" + m.label + "/" + V).c_str(), BM_Frame, m, s);
      b->ArgName("threads")->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
      if (hardwareThreads() > 1) b->Arg(hardwareThreads());
      auto* bind = benchmark::RegisterBenchmark(("BM_Bind/" + m.label + "/" + V).c_str(), BM_Bind, m, s);
      bind->Unit(benchmark::kMillisecond)->UseRealTime();
      if (s >= 2) bind->Iterations(1);
    }
    benchmark::RegisterBenchmark(("BM_Harmonic/" + V).c_str(), BM_Harmonic, s)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(1);
    benchmark::RegisterBenchmark(("BM_ReadObj/" + V).c_str(), BM_ReadObj, s)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(1);
    benchmark::RegisterBenchmark(("BM_WriteObj/" + V).c_str(),
                                 writeBenchmark<void (*)(const std::filesystem::path&, const Level&)>, s,
                                 std::string("frame.obj"),
                                 +[](const std::filesystem::path& p, const Level& l) {
                                   io::writeObj(p, l.character.mesh.V, l.character.mesh.F);
                                 })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(1);
    benchmark::RegisterBenchmark(
        ("BM_WriteNpy/" + V).c_str(), writeBenchmark<void (*)(const std::filesystem::path&, const Level&)>, s,
        std::string("frame.npy"),
        +[](const std::filesystem::path& p, const Level& l) { io::writeNpy(p, l.character.mesh.V); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(1);
    benchmark::RegisterBenchmark(
        ("BM_WriteDmatBinary/" + V).c_str(), writeBenchmark<void (*)(const std::filesystem::path&, const Level&)>, s,
        std::string("weights.dmat"),
        +[](const std::filesystem::path& p, const Level& l) { io::writeDmatBinary(p, l.weights); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(1);
  }
  // The binds on the hand (libigl's side: ../shared/peer, docs/performance.md).
  benchmark::RegisterBenchmark("BM_Bind/lbs/hand", BM_Bind, methods()[0], -1)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("BM_Bind/perface/hand", BM_Bind, methods()[2], -1)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
