// `skinning`: the command-line host. Every subcommand loads the plugins found at
// run time (see core/include/skinning/plugin/plugin_manager.h) and drives a
// skinning::Session; `skinning COMMAND --help` describes each one.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "arguments.h"
#include "skinning/error.h"
#include "skinning/handle_comparison.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/session.h"

namespace fs = std::filesystem;
using namespace skinning;
using skinning::cli::Arguments;

namespace {

struct Command {
  std::string name;
  std::string usage;
  std::string summary;
  std::vector<std::string> valueOptions;
  std::vector<std::string> flags;
  std::function<int(const Arguments&, PluginManager&)> run;
};

void printStatistics(const Statistics& stats, const std::string& indent = "  ") {
  const auto flags = std::cout.flags();
  const auto precision = std::cout.precision(6);
  std::cout << std::defaultfloat << std::setprecision(6);
  for (const auto& [name, value] : stats) std::cout << indent << name << ": " << value << '\n';
  std::cout.flags(flags);
  std::cout.precision(precision);
}

std::string datasetArgument(const Arguments& args) {
  if (args.positional().size() != 1) throw Error("expected exactly one dataset folder (DIR)");
  return args.positional()[0];
}

// --duration D, or --rate R (reference frames per second), else the default.
double animationDuration(const Arguments& args, const Animation& animation) {
  if (args.has("duration") && args.has("rate")) throw Error("give --duration or --rate, not both");
  if (args.has("rate")) return animation.durationForFrameRate(args.number("rate", 30.0));
  const double D = args.number("duration", animation.defaultDuration());
  if (!(D > 0)) throw Error("--duration must be positive");
  return D;
}

double partitionOfUnityError(const Eigen::MatrixXd& W) {
  return W.rows() == 0 ? 0.0 : (W.rowwise().sum().array() - 1.0).abs().maxCoeff();
}

// Handles from --handles NAME (+ --handles-param), weights from --weights FILE or
// --solver NAME (+ --solver-param); shared by the commands that need weights.
void prepareWeights(Session& session, const Arguments& args, const std::string& solverParamOption) {
  // Check every method and parameter of the command line before any work starts.
  const Registry& r = session.registry();
  r.handleSelectors.parameters(args.value("handles", "file"), args.all("handles-param"), "handle selector");
  if (!args.has("weights"))
    r.weightSolvers.parameters(args.value("solver", "harmonic"), args.all(solverParamOption), "weight solver");
  session.selectHandles({args.value("handles", "file"), args.all("handles-param")});
  if (auto file = args.value("weights")) {
    session.setWeights(io::readDmat(*file));
    std::cout << "weights: read " << *file << '\n';
    return;
  }
  const std::string solver = args.value("solver", "harmonic");
  session.solveWeights({solver, args.all(solverParamOption)});
  std::cout << "weights: " << solver << " in " << std::fixed << std::setprecision(1) << session.weightsMilliseconds()
            << " ms, partition-of-unity error " << std::scientific << std::setprecision(2)
            << partitionOfUnityError(session.weights()) << std::defaultfloat << std::setprecision(6) << '\n';
  printStatistics(session.weightSolver()->statistics());
}

// ---- commands --------------------------------------------------------------

int cmdPlugins(const Arguments&, PluginManager& plugins) {
  const Registry& r = plugins.registry();
  auto list = [](const auto& all, const char* kind) {
    for (const auto& p : all)
      std::cout << std::left << std::setw(16) << kind << std::setw(12) << p.name << p.library << '\n';
  };
  list(r.handleSelectors.all(), "handle-selector");
  list(r.weightSolvers.all(), "weight-solver");
  list(r.deformers.all(), "deformer");
  if (r.handleSelectors.all().empty() && r.weightSolvers.all().empty() && r.deformers.all().empty()) {
    std::cout << "no plugins found; searched:\n";
    for (const auto& dir : PluginManager::defaultSearchPath()) std::cout << "  " << dir.string() << '\n';
  }
  if (!plugins.failures().empty()) {
    std::cout << "refused:\n";
    for (const auto& f : plugins.failures()) std::cout << "  " << f.file << ": " << f.reason << '\n';
  }
  return 0;
}

int cmdDescribe(const Arguments& args, PluginManager& plugins) {
  const Registry& r = plugins.registry();
  auto describe = [&](const auto& all, const char* kind) {
    for (const auto& p : all) {
      if (!args.positional().empty() &&
          std::find(args.positional().begin(), args.positional().end(), p.name) == args.positional().end())
        continue;
      std::cout << kind << " " << p.name << ": " << p.description << '\n';
      if (p.capabilities.needsExamples) std::cout << "  needs example poses\n";
      for (const auto& s : p.parameters) {
        std::cout << "  --param " << s.name << "=<" << toString(s.type) << "> (default "
                  << ParameterSet(p.parameters).toText(s.name) << ")";
        if (s.type == ParameterType::Choice) {
          std::cout << " one of:";
          for (const auto& c : s.choices) std::cout << ' ' << c;
        } else if ((s.type == ParameterType::Number || s.type == ParameterType::Integer) && std::isfinite(s.minimum) &&
                   std::isfinite(s.maximum)) {
          std::cout << " in [" << s.minimum << ", " << s.maximum << "]";
        }
        std::cout << "\n      " << s.help << '\n';
      }
    }
  };
  describe(r.handleSelectors.all(), "handle-selector");
  describe(r.weightSolvers.all(), "weight-solver");
  describe(r.deformers.all(), "deformer");
  return 0;
}

int cmdInfo(const Arguments& args, PluginManager&) {
  const fs::path dir = datasetArgument(args);
  const Character c = Character::load(dir);
  const Components components = connectedComponents(c.mesh);
  const int K = c.skeleton.boneCount();
  std::cout << "dataset:              " << dir.string() << '\n'
            << "vertices:             " << c.mesh.vertexCount() << '\n'
            << "faces:                " << c.mesh.faceCount() << '\n'
            << "connected components: " << components.count << '\n'
            << "bones:                " << K << '\n'
            << "roots:                " << c.skeleton.roots().size() << " (";
  for (std::size_t i = 0; i < c.skeleton.roots().size(); ++i) std::cout << (i ? " " : "") << c.skeleton.roots()[i];
  std::cout << ")\n"
            << "reference frames:     " << (c.animation ? c.animation->frameCount() : 0) << '\n'
            << "example poses:        " << c.examples.size() << '\n';
  if (!fs::exists(c.handlesPath())) {
    std::cout << "handles:              none (no handles.dmat)\n";
    return 0;
  }
  const Eigen::VectorXi H = loadHandles(c.handlesPath(), c.mesh.vertexCount(), K);
  const std::vector<int> counts = handleCounts(H, K);
  std::cout << "handle vertices per bone (handles.dmat):\n";
  for (int k = 0; k < K; ++k) std::cout << "  bone " << std::setw(3) << k << ": " << counts[k] << '\n';
  std::vector<int> empty;
  for (int k = 0; k < K; ++k)
    if (counts[k] == 0) empty.push_back(k);
  std::cout << "bones without handle vertices: " << empty.size();
  for (int k : empty) std::cout << ' ' << k;
  std::vector<int> componentHasHandle(components.count, 0), componentSize(components.count, 0);
  for (Eigen::Index v = 0; v < H.size(); ++v) {
    ++componentSize[components.label(v)];
    if (H(v) >= 0) componentHasHandle[components.label(v)] = 1;
  }
  int loose = 0, looseVertices = 0;
  for (int i = 0; i < components.count; ++i)
    if (!componentHasHandle[i]) {
      ++loose;
      looseVertices += componentSize[i];
    }
  std::cout << "\ncomponents without handle vertices: " << loose << " (" << looseVertices << " vertices)\n";
  return 0;
}

int cmdSkeleton(const Arguments& args, PluginManager&) {
  const Character c = Character::load(datasetArgument(args));
  if (!c.animation) throw Error("dataset has no pose.dmat");
  const double duration = animationDuration(args, *c.animation);
  const bool loop = args.has("loop");
  const bool asMesh = args.has("mesh");
  const double radius = 0.01 * boundingBoxDiagonal(c.mesh.V);
  auto write = [&](double t, const fs::path& out) {
    const SkeletonPose pose = forwardKinematics(c.skeleton, c.animation->sample(t, duration, loop));
    Eigen::MatrixXd heads, tails;
    posedBones(c.skeleton, pose, heads, tails);
    if (asMesh) {
      const Mesh m = skeletonMesh(heads, tails, radius);
      io::writeObj(out, m.V, m.F);
      return;
    }
    const int K = c.skeleton.boneCount();
    Eigen::MatrixXd J(2 * K, 3);
    Eigen::MatrixXi E(K, 2);
    for (int b = 0; b < K; ++b) {
      J.row(2 * b) = heads.row(b);
      J.row(2 * b + 1) = tails.row(b);
      E.row(b) << 2 * b, 2 * b + 1;
    }
    io::writeObj(out, J, Eigen::MatrixXi(0, 3), E);
  };
  if (auto dir = args.value("out-dir")) {
    const long long frames = args.integer("frames", 30);
    if (frames < 1) throw Error("--frames must be at least 1");
    fs::create_directories(*dir);
    for (long long i = 0; i < frames; ++i) {
      const double t = frames == 1 ? 0.0 : duration * static_cast<double>(i) / static_cast<double>(frames - 1);
      char name[64];
      std::snprintf(name, sizeof name, "skeleton_%04lld.obj", i);
      write(t, fs::path(*dir) / name);
    }
    std::cout << "wrote " << frames << " skeleton frames over " << duration << " s to " << *dir << '\n';
  } else {
    const double t = args.number("time", 0.0);
    const std::string out = args.required("out");
    write(t, out);
    std::cout << "wrote skeleton at t = " << t << " s of " << duration << " s (" << c.skeleton.boneCount()
              << " bones) to " << out << '\n';
  }
  return 0;
}

int cmdHandles(const Arguments& args, PluginManager& plugins) {
  Session session(plugins.registry(), Character::load(datasetArgument(args)));
  const std::string name = args.value("handles", "file");
  session.selectHandles({name, args.all("param")});
  const int K = session.character().skeleton.boneCount();
  const std::vector<int> counts = handleCounts(session.handles(), K);
  std::cout << "handle selector " << name << ": " << (session.handles().array() >= 0).count() << " of "
            << session.handles().size() << " vertices in " << std::fixed << std::setprecision(2)
            << session.handlesMilliseconds() << " ms\n"
            << std::defaultfloat << std::setprecision(6);
  printStatistics(session.handleSelector()->statistics());
  if (auto other = args.value("compare-to")) {
    Session reference(plugins.registry(), session.character());
    reference.selectHandles({*other, {}});
    std::cout << "compared with " << *other << ":\n"
              << formatHandleComparison(compareHandles(session.handles(), reference.handles(), K));
  } else {
    for (int k = 0; k < K; ++k) std::cout << "  bone " << std::setw(3) << k << ": " << counts[k] << '\n';
  }
  int empty = 0;
  for (int k = 0; k < K; ++k) empty += counts[k] == 0;
  if (empty) {
    std::cout << "bones without handle vertices:";
    for (int k = 0; k < K; ++k)
      if (counts[k] == 0) std::cout << ' ' << k;
    std::cout << '\n';
  }
  if (auto out = args.value("out")) {
    io::writeDmat(*out, Eigen::MatrixXi(session.handles()));
    std::cout << "wrote " << *out << '\n';
  }
  return 0;
}

int cmdWeights(const Arguments& args, PluginManager& plugins) {
  Session session(plugins.registry(), Character::load(datasetArgument(args)));
  prepareWeights(session, args, "param");
  const std::string out = args.required("out");
  io::writeDmat(out, session.weights());
  std::cout << "wrote " << session.weights().rows() << " x " << session.weights().cols() << " weights to " << out
            << '\n';
  return 0;
}

void printDeformerSummary(Session& session, const std::string& name) {
  std::cout << "deformer: " << name << " bound in " << std::fixed << std::setprecision(1) << session.bindMilliseconds()
            << " ms\n"
            << std::defaultfloat << std::setprecision(6);
  printStatistics(session.deformer().statistics());
}

// Deforms `frames` evenly spaced instants of [0, duration] and writes them as
// DIR/frame_NNNN.obj; returns the mean milliseconds of FK + deform per frame.
double writeFrames(Session& session, double duration, long long frames, bool loop, const fs::path& dir) {
  const Character& c = session.character();
  fs::create_directories(dir);
  Eigen::MatrixXd V;
  double total = 0;
  for (long long i = 0; i < frames; ++i) {
    const double t = frames == 1 ? 0.0 : duration * static_cast<double>(i) / static_cast<double>(frames - 1);
    const auto start = std::chrono::steady_clock::now();
    session.deform(c.animation->sample(t, duration, loop), V);
    total += millisecondsSince(start);
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04lld.obj", i);
    io::writeObj(dir / name, V, c.mesh.F);
  }
  return total / static_cast<double>(frames);
}

int cmdDeform(const Arguments& args, PluginManager& plugins) {
  Session session(plugins.registry(), Character::load(datasetArgument(args)));
  const std::string deformer = args.value("deformer", "lbs");
  plugins.registry().deformers.parameters(deformer, args.all("param"), "deformer");
  prepareWeights(session, args, "solver-param");
  session.bindDeformer({deformer, args.all("param")});
  printDeformerSummary(session, deformer);
  const Character& c = session.character();
  Eigen::MatrixXd V;
  if (auto posePath = args.value("pose")) {
    session.deform(loadPose(c.skeleton, *posePath), V);
    io::writeObj(args.required("out"), V, c.mesh.F);
    std::cout << "wrote " << args.required("out") << " deformed to the pose in " << *posePath << '\n';
    return 0;
  }
  if (!c.animation) throw Error("dataset has no pose.dmat; use --pose FILE");
  const double duration = animationDuration(args, *c.animation);
  const bool loop = args.has("loop");
  if (auto dir = args.value("out-dir")) {
    const long long frames = args.integer("frames", 30);
    if (frames < 1) throw Error("--frames must be at least 1");
    const double msPerFrame = writeFrames(session, duration, frames, loop, *dir);
    std::cout << "wrote " << frames << " frames over " << duration << " s to " << *dir << " (FK + deform " << std::fixed
              << std::setprecision(3) << msPerFrame << " ms per frame)\n"
              << std::defaultfloat << std::setprecision(6);
  } else {
    const double t = args.number("time", 0.0);
    session.deform(c.animation->sample(t, duration, loop), V);
    io::writeObj(args.required("out"), V, c.mesh.F);
    std::cout << "wrote " << args.required("out") << " at t = " << t << " s of " << duration << " s\n";
  }
  return 0;
}

int cmdUnpose(const Arguments& args, PluginManager& plugins) {
  Session session(plugins.registry(), Character::load(datasetArgument(args)));
  const std::string deformer = args.value("deformer", "context");
  plugins.registry().deformers.parameters(deformer, args.all("param"), "deformer");
  prepareWeights(session, args, "solver-param");
  session.bindDeformer({deformer, args.all("param")});
  printDeformerSummary(session, deformer);
  const auto unposed = session.deformer().unposedExamples();
  if (unposed.empty()) throw Error("deformer '" + deformer + "' does not unpose examples");
  const fs::path dir = args.required("out-dir");
  fs::create_directories(dir);
  for (std::size_t j = 0; j < unposed.size(); ++j) {
    const fs::path out = dir / (session.character().examples[j].name + "_unposed.obj");
    io::writeObj(out, unposed[j], session.character().mesh.F);
    const double rms = std::sqrt((unposed[j] - session.character().mesh.V).rowwise().squaredNorm().mean());
    std::cout << "wrote " << out.string() << " (RMS distance to the rest shape " << rms << ")\n";
  }
  return 0;
}

fs::path defaultCharacterDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  for (const fs::path& candidate :
       {exe.parent_path() / "../share/skinning/default", fs::path(SKINNING_SOURCE_DATA_DIR) / "default"})
    if (fs::exists(candidate / "rest.obj")) return candidate;
  throw Error("default character not found (expected data/default/rest.obj in the source tree)");
}

int cmdDemo(const Arguments& args, PluginManager& plugins) {
  const fs::path dir = args.positional().empty() ? defaultCharacterDir() : fs::path(args.positional()[0]);
  const fs::path out = args.value("out-dir", "demo-output");
  const long long frames = args.integer("frames", 24);
  std::cout << "== skinning demo on " << fs::weakly_canonical(dir).string() << "\n\n-- plugins\n";
  cmdPlugins(args, plugins);
  Session session(plugins.registry(), Character::load(dir));
  const Character& c = session.character();
  std::cout << "\n-- character: " << c.mesh.vertexCount() << " vertices, " << c.mesh.faceCount() << " faces, "
            << c.skeleton.boneCount() << " bones, " << (c.animation ? c.animation->frameCount() : 0)
            << " reference frames, " << c.examples.size() << " example poses\n";
  if (!c.animation) throw Error("the demo needs an animation (pose.dmat)");

  std::cout << "\n-- handles\n";
  const std::string selector = fs::exists(c.handlesPath()) ? "file" : "geometric";
  for (const auto& info : plugins.registry().handleSelectors.all()) {
    Session s(plugins.registry(), c);
    s.selectHandles({info.name, {}});
    std::cout << "  " << std::left << std::setw(10) << info.name << std::right << (s.handles().array() >= 0).count()
              << " handle vertices in " << std::fixed << std::setprecision(2) << s.handlesMilliseconds() << " ms\n"
              << std::defaultfloat << std::setprecision(6);
  }
  session.selectHandles({selector, {}});
  std::cout << "  using '" << selector << "'\n\n-- weights\n";
  session.solveWeights({"harmonic", {}});
  std::cout << "  harmonic: " << std::fixed << std::setprecision(2) << session.weightsMilliseconds()
            << " ms, partition-of-unity error " << std::scientific << partitionOfUnityError(session.weights())
            << std::defaultfloat << std::setprecision(6) << '\n';
  printStatistics(session.weightSolver()->statistics(), "    ");
  fs::create_directories(out);
  io::writeDmat(out / "weights.dmat", session.weights());

  const double duration = c.animation->defaultDuration();
  std::cout << "\n-- deformers (" << frames << " frames over " << duration << " s, written to " << out.string()
            << ")\n";
  for (const auto& info : plugins.registry().deformers.all()) {
    if (info.capabilities.needsExamples && c.examples.empty()) {
      std::cout << "  " << std::left << std::setw(10) << info.name << std::right << "skipped (needs example poses)\n";
      continue;
    }
    session.bindDeformer({info.name, {}});
    const double msPerFrame = writeFrames(session, duration, frames, false, out / info.name);
    std::cout << "  " << std::left << std::setw(10) << info.name << std::right << "bind " << std::fixed
              << std::setprecision(2) << session.bindMilliseconds() << " ms, " << std::setprecision(3) << msPerFrame
              << " ms per frame (FK + deform)\n"
              << std::defaultfloat << std::setprecision(6);
  }
  std::cout << "\ndone: frames are OBJ files under " << out.string() << '\n';
  return 0;
}

const std::vector<std::string> kWeightOptions = {"handles", "handles-param", "solver", "solver-param", "weights"};

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::vector<Command> commands() {
  return {
      {"plugins",
       "skinning plugins",
       "list the loaded plugins (kind, name, library) and the refused libraries",
       {},
       {},
       cmdPlugins},
      {"describe", "skinning describe [NAME...]", "describe plugins and their parameters", {}, {}, cmdDescribe},
      {"info",
       "skinning info DIR",
       "counts of a dataset: vertices, faces, components, bones, roots, frames, handles per bone",
       {},
       {},
       cmdInfo},
      {"skeleton",
       "skinning skeleton DIR [--duration D | --rate R] [--loop] [--mesh] (--time T --out joints.obj | --frames N "
       "--out-dir DIR)",
       "posed skeleton (joints as OBJ vertices, bones as 'l' lines; --mesh: cylinders and spheres)",
       {"duration", "rate", "time", "out", "frames", "out-dir"},
       {"loop", "mesh"},
       cmdSkeleton},
      {"handles",
       "skinning handles DIR [--handles NAME] [--param k=v ...] [--compare-to NAME] [--out H.dmat]",
       "select handle vertices; per-bone counts or a comparison table (IoU, coverage)",
       {"handles", "param", "compare-to", "out"},
       {},
       cmdHandles},
      {"weights",
       "skinning weights DIR [--handles NAME] [--handles-param k=v] [--solver NAME] [--param k=v ...] --out W.dmat",
       "solve skinning weights and write them (#V x K .dmat)",
       {"handles", "handles-param", "solver", "param", "out"},
       {},
       cmdWeights},
      {"deform",
       "skinning deform DIR [--handles NAME] [--solver NAME | --weights W.dmat] [--deformer NAME] [--param k=v ...]\n"
       "                ([--duration D | --rate R] [--loop] (--time T --out FILE.obj | --frames N --out-dir DIR) | "
       "--pose POSE.dmat --out FILE.obj)\n"
       "  --duration: total seconds (default: 30 reference frames per second, at least 2 s); --rate: reference frames "
       "per second",
       "deform the mesh along the animation or to one pose",
       concat(kWeightOptions, {"deformer", "param", "duration", "rate", "time", "out", "frames", "out-dir", "pose"}),
       {"loop"},
       cmdDeform},
      {"unpose",
       "skinning unpose DIR [--handles NAME] [--solver NAME | --weights W.dmat] [--deformer context] [--param "
       "mode=...] --out-dir DIR",
       "write the unposed example shapes of a deformer that learns from examples",
       concat(kWeightOptions, {"deformer", "param", "out-dir"}),
       {},
       cmdUnpose},
      {"demo",
       "skinning demo [DIR] [--out-dir DIR] [--frames N]",
       "headless demo: every selector, harmonic weights, every deformer along the animation (default: data/default)",
       {"out-dir", "frames"},
       {},
       cmdDemo},
  };
}

void printUsage() {
  std::cout << "skinning: skeletal deformation of triangle meshes\n\nusage:\n";
  for (const auto& c : commands()) std::cout << "  " << std::left << std::setw(10) << c.name << c.summary << '\n';
  std::cout << "\n'skinning COMMAND --help' shows a command's options. Plugins are searched in "
               "$SKINNING_PLUGIN_PATH, next to the executable and in the build tree.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    printUsage();
    return argc < 2 ? 1 : 0;
  }
  const std::string name = argv[1];
  const auto all = commands();
  auto it = std::find_if(all.begin(), all.end(), [&](const Command& c) { return c.name == name; });
  if (it == all.end()) {
    std::cerr << "skinning: unknown command '" << name << "'\n";
    printUsage();
    return 2;
  }
  try {
    Arguments args(argc, argv, 2, it->valueOptions, it->flags);
    if (args.helpRequested()) {
      std::cout << "usage: " << it->usage << "\n\n" << it->summary << '\n';
      return 0;
    }
    PluginManager plugins;
    plugins.loadDefaultPaths();
    return it->run(args, plugins);
  } catch (const std::exception& e) {
    std::cerr << "skinning " << name << ": error: " << e.what() << '\n';
    return 1;
  }
}
