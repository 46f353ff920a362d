// `skinning`: the command-line host. Every subcommand loads the plugins found at
// run time (see core/include/skinning/plugin/plugin_manager.h) and drives a
// skinning::Session; `skinning COMMAND --help` describes each one.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "arguments.h"
#include "evaluation.h"
#include "plan_file.h"
#include "progress.h"
#include "skinning/error.h"
#include "skinning/handle_comparison.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"
#include "skinning/io/output_file.h"
#include "skinning/io/skeleton_io.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/session.h"
#include "skinning/parallel.h"
#include "skinning/geometry/subdivision.h"
#include "skinning/io/npy.h"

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

// More frames than any animation needs; a typo such as --frames 1000000000 is an
// error instead of a full disk.
constexpr long long kMaxFrames = 100000;

std::string formatNumber(double x) {
  std::ostringstream out;
  out << std::setprecision(6) << x;
  return out.str();
}

// Output options are checked before any work: --out must be a file that can be
// written, --out-dir a folder that can be written or created, and only one of them.
void checkOutputOptions(const Arguments& args) {
  if (args.has("out") && args.has("out-dir")) throw Error("give --out FILE or --out-dir DIR, not both");
  if (auto out = args.value("out")) io::checkWritableFile(*out);
  if (auto dir = args.value("out-dir")) io::checkWritableDirectory(*dir);
}

long long frameCount(const Arguments& args, long long fallback, long long minimum) {
  return args.integer("frames", fallback, minimum, kMaxFrames);
}

// Refuses to start writing `frames` OBJ files of the mesh when the file system
// holding `dir` clearly has no room for them (the writer needs about 60 bytes a
// vertex and 25 a face).
void checkRoomForFrames(const fs::path& dir, long long frames, const Mesh& mesh) {
  const double bytes = static_cast<double>(frames) *
                       (60.0 * static_cast<double>(mesh.vertexCount()) + 25.0 * static_cast<double>(mesh.faceCount()));
  const long long available = io::availableBytes(dir);
  if (available >= 0 && bytes > static_cast<double>(available))
    throw Error(dir.string() + ": " + std::to_string(frames) + " frames need about " + formatNumber(bytes / 1e6) +
                " MB, only " + formatNumber(static_cast<double>(available) / 1e6) + " MB are free there");
}

std::string datasetArgument(const Arguments& args) {
  if (args.positional().size() != 1) throw Error("expected exactly one character: a dataset folder or a file");
  return args.positional()[0];
}

// The character named on the command line: a course folder or a file (glTF, ...),
// with the clip chosen by --animation N|NAME|all.
Character characterArgument(const Arguments& args, const PluginManager& plugins) {
  return loadCharacter(plugins.registry(), datasetArgument(args), args.value("animation", "all"));
}

// A character without any animation cannot be played.
const Animation& animationOf(const Character& c) {
  if (!c.animation)
    throw Error(c.directory.string() + " has no animation (no pose.dmat, or no clip in the file); use --pose FILE");
  return *c.animation;
}

// --duration D, or --rate R (reference frames per second), else the default.
double animationDuration(const Arguments& args, const Animation& animation) {
  if (args.has("duration") && args.has("rate")) throw Error("give --duration or --rate, not both");
  if (args.has("rate")) {
    const double rate = args.number("rate", 30.0);
    if (!(rate > 0)) throw Error("--rate must be positive");
    const double D = animation.durationForFrameRate(rate);
    if (!(D > 0))
      throw Error("--rate " + formatNumber(rate) + " gives a duration of " + formatNumber(D) +
                  " s for " + std::to_string(animation.frameCount()) + " reference frames; it must be positive");
    return D;
  }
  const double D = args.number("duration", animation.defaultDuration());
  if (!(D > 0)) throw Error("--duration must be positive");
  return D;
}

// --time T, which must lie in the animation's [0, D].
double timeArgument(const Arguments& args, double duration) {
  const double t = args.number("time", 0.0);
  if (t < 0 || t > duration)
    throw Error("--time " + formatNumber(t) + " is outside the animation, which lasts [0, " + formatNumber(duration) +
                "] s");
  return t;
}

double partitionOfUnityError(const Eigen::MatrixXd& W) {
  return W.rows() == 0 ? 0.0 : (W.rowwise().sum().array() - 1.0).abs().maxCoeff();
}

// Handles from --handles NAME (+ --handles-param), weights from --weights FILE or
// --solver NAME (+ --solver-param); shared by the commands that need weights.
void prepareWeights(Session& session, const Arguments& args, const std::string& solverParamOption) {
  // Check every method and parameter of the command line before any work starts.
  const Registry& r = session.registry();
  const std::string handles = args.value("handles", defaultHandleSelector(session.character()));
  r.handleSelectors.parameters(handles, args.all("handles-param"), "handle selector");
  const std::string solverName = args.value("solver", "harmonic");
  const bool ownWeights = !args.has("weights") &&
                          r.weightSolvers.get(solverName, "weight solver").capabilities.usesCharacterWeights;
  if (!args.has("weights")) r.weightSolvers.parameters(solverName, args.all(solverParamOption), "weight solver");
  if (!ownWeights || args.has("handles")) session.selectHandles({handles, args.all("handles-param")});
  if (auto file = args.value("weights")) {
    session.setWeights(io::readDmat(*file));
    std::cout << "weights: read " << *file << '\n';
    return;
  }
  const std::string solver = args.value("solver", "harmonic");
  {
    cli::ProgressPrinter progress("weights: " + solver);
    session.solveWeights({solver, args.all(solverParamOption)}, progress.callback());
  }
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
  for (const auto& p : r.characterReaders.all()) {
    std::string extensions;
    for (const auto& e : p.fileExtensions) extensions += (extensions.empty() ? "" : " ") + e;
    std::cout << std::left << std::setw(16) << "reader" << std::setw(12) << p.name << p.library << " (" << extensions
              << ")\n";
  }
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
  for (const auto& name : args.positional())
    if (!r.handleSelectors.find(name) && !r.weightSolvers.find(name) && !r.deformers.find(name)) {
      std::string known;
      for (const auto& p : r.handleSelectors.all()) known += " " + p.name;
      for (const auto& p : r.weightSolvers.all()) known += " " + p.name;
      for (const auto& p : r.deformers.all()) known += " " + p.name;
      throw Error("no plugin named '" + name + "' (loaded:" + (known.empty() ? " none" : known) + ")");
    }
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

int cmdInfo(const Arguments& args, PluginManager& plugins) {
  const fs::path dir = datasetArgument(args);
  const Character c = characterArgument(args, plugins);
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
            << "example poses:        " << c.examples.size() << '\n'
            << "weights:              "
            << (c.weights ? "present (" + std::to_string(c.weights->cols()) + " bones; --solver file uses them)"
                          : std::string("none of its own"))
            << '\n';
  if (!c.clips.empty()) {
    std::cout << "animation clips:      " << c.clips.size() << '\n';
    for (std::size_t i = 0; i < c.clips.size(); ++i)
      std::cout << "  " << i << ": '" << c.clips[i].name << "' " << formatNumber(c.clips[i].clip->duration())
                << " s, " << c.clips[i].clip->keyTimes().size() << " keys\n";
    std::cout << "playing:              " << args.value("animation", "all") << " ("
              << formatNumber(c.animation->defaultDuration()) << " s)\n";
  }
  if (!c.boneNames.empty()) {
    std::cout << "bone names:          ";
    for (int k = 0; k < K; ++k) std::cout << ' ' << k << ':' << c.boneNames[static_cast<std::size_t>(k)];
    std::cout << '\n';
  }
  std::error_code ec;
  if (!fs::is_regular_file(c.handlesPath(), ec)) {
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

// Options that only apply to one output form are refused with the other, instead
// of being silently ignored.
void checkFrameOptions(const Arguments& args) {
  if (!args.has("out") && !args.has("out-dir")) throw Error("give --out FILE (one instant) or --out-dir DIR (frames)");
  if (args.has("out-dir") && args.has("time")) throw Error("--time applies to --out; --out-dir writes --frames frames");
  const bool npy = args.has("out") && fs::path(args.value("out", "")).extension() == ".npy";
  if (args.has("out") && args.has("frames") && !npy)
    throw Error("--frames applies to --out-dir and to --out FRAMES.npy; --out FILE.obj writes one instant");
  if (npy && args.has("time")) throw Error("--out FRAMES.npy writes --frames frames; --time does not apply");
  if (args.has("dtype") && !npy) throw Error("--dtype applies to --out FRAMES.npy");
}

// Writes `frames` evenly spaced instants of [0, duration] as DIR/PREFIXNNNN.obj,
// all or nothing (an earlier run's frames are replaced only when every new one is
// written); `write(t, out)` writes one instant.
void writeFrameFolder(const fs::path& dir, const std::string& prefix, long long frames, double duration,
                      const std::function<void(double, std::ostream&)>& write) {
  io::OutputFolder folder(dir, prefix, ".obj");
  for (long long i = 0; i < frames; ++i) {
    const double t = frames == 1 ? 0.0 : duration * static_cast<double>(i) / static_cast<double>(frames - 1);
    char name[64];
    std::snprintf(name, sizeof name, "%s%04lld.obj", prefix.c_str(), i);
    folder.write(name, [&](std::ostream& out) { write(t, out); });
  }
  if (const int stale = folder.commit())
    std::cout << "removed " << stale << " " << prefix << "*.obj files of an earlier run from " << dir.string() << '\n';
}

int cmdSkeleton(const Arguments& args, PluginManager& plugins) {
  checkOutputOptions(args);
  checkFrameOptions(args);
  const Character c = characterArgument(args, plugins);
  const double duration = animationDuration(args, animationOf(c));
  const bool loop = args.has("loop");
  const bool asMesh = args.has("mesh");
  const double radius = 0.01 * boundingBoxDiagonal(c.mesh.V);
  auto write = [&](double t, std::ostream& out) {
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
    const long long frames = frameCount(args, 30, 1);
    writeFrameFolder(*dir, "skeleton_", frames, duration, write);
    std::cout << "wrote " << frames << " skeleton frames over " << duration << " s to " << *dir << '\n';
  } else {
    const double t = timeArgument(args, duration);
    const std::string out = args.required("out");
    io::writeFileAtomically(out, [&](std::ostream& stream) { write(t, stream); });
    std::cout << "wrote skeleton at t = " << t << " s of " << duration << " s (" << c.skeleton.boneCount()
              << " bones) to " << out << '\n';
  }
  return 0;
}

int cmdHandles(const Arguments& args, PluginManager& plugins) {
  checkOutputOptions(args);
  Session session(plugins.registry(), characterArgument(args, plugins));
  const std::string name = args.value("handles", defaultHandleSelector(session.character()));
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
  const std::string out = args.required("out");
  checkOutputOptions(args);
  Session session(plugins.registry(), characterArgument(args, plugins));
  prepareWeights(session, args, "param");
  if (args.has("binary"))
    io::writeDmatBinary(out, session.weights());  // libigl's binary layout: 8 bytes a value, read back bit-exact
  else
    io::writeDmat(out, session.weights());
  std::cout << "wrote " << session.weights().rows() << " x " << session.weights().cols()
            << (args.has("binary") ? " weights (binary) to " : " weights to ") << out
            << '\n';
  return 0;
}

// The statistics printed after bind, to tell deform-time ones apart later.
Statistics& lastBindStatistics() {
  static Statistics statistics;
  return statistics;
}

void printDeformerSummary(Session& session, const std::string& name) {
  std::cout << "deformer: " << name << " bound in " << std::fixed << std::setprecision(1) << session.bindMilliseconds()
            << " ms\n"
            << std::defaultfloat << std::setprecision(6);
  lastBindStatistics() = session.deformer().statistics();
  printStatistics(lastBindStatistics());
}

// What the deformer measured on the last frame, when it differs from what it
// reported after bind (deform-time statistics, e.g. a per-frame residual).
void printDeformStatistics(Session& session) {
  const Statistics afterRun = session.deformer().statistics();
  if (afterRun.empty() || afterRun == lastBindStatistics()) return;
  std::cout << "deformer statistics after the last frame:\n";
  printStatistics(afterRun);
}

// Binds the deformer, reporting progress of a long bind.
void bindDeformer(Session& session, const MethodChoice& method) {
  cli::ProgressPrinter progress("bind: " + method.name);
  session.bindDeformer(method, progress.callback());
}

// Deforms `frames` evenly spaced instants of [0, duration] and writes them as
// DIR/frame_NNNN.obj (all or nothing, see writeFrameFolder); returns the mean
// milliseconds of FK + deform per frame.
double writeFrames(Session& session, double duration, long long frames, bool loop, const fs::path& dir) {
  const Character& c = session.character();
  checkRoomForFrames(dir, frames, c.mesh);
  Eigen::MatrixXd V;
  double total = 0;
  writeFrameFolder(dir, "frame_", frames, duration, [&](double t, std::ostream& out) {
    const auto start = std::chrono::steady_clock::now();
    session.deform(c.animation->sample(t, duration, loop), V);
    total += millisecondsSince(start);
    io::writeObj(out, V, c.mesh.F);
  });
  return total / static_cast<double>(frames);
}

int cmdDeform(const Arguments& args, PluginManager& plugins) {
  checkOutputOptions(args);
  if (args.has("pose")) {
    if (args.has("out-dir") || args.has("time") || args.has("frames"))
      throw Error("--pose writes one shape to --out; --time, --frames and --out-dir do not apply");
    args.required("out");
  } else {
    checkFrameOptions(args);
  }
  Session session(plugins.registry(), characterArgument(args, plugins));
  const std::string deformer = args.value("deformer", "lbs");
  plugins.registry().deformers.parameters(deformer, args.all("param"), "deformer");
  const Character& c = session.character();
  double duration = 0;
  if (!args.has("pose")) {
    duration = animationDuration(args, animationOf(c));
    if (!args.has("out-dir")) timeArgument(args, duration);  // checked before the solve
  }
  const PoseParameters pose = args.has("pose") ? loadPose(c.skeleton, args.required("pose")) : PoseParameters();
  prepareWeights(session, args, "solver-param");
  bindDeformer(session, {deformer, args.all("param")});
  printDeformerSummary(session, deformer);
  Eigen::MatrixXd V;
  if (auto posePath = args.value("pose")) {
    session.deform(pose, V);
    io::writeObj(args.required("out"), V, c.mesh.F);
    std::cout << "wrote " << args.required("out") << " deformed to the pose in " << *posePath << '\n';
    printDeformStatistics(session);
    return 0;
  }
  const bool loop = args.has("loop");
  if (auto out = args.value("out"); out && fs::path(*out).extension() == ".npy") {
    // Every frame in one binary array (frames, #V, 3), C order: numpy.load(path).
    const long long frames = frameCount(args, 30, 1);
    const std::string dtype = args.value("dtype", "float64");
    if (dtype != "float64" && dtype != "float32") throw Error("--dtype must be float64 or float32, got '" + dtype + "'");
    const auto started = std::chrono::steady_clock::now();
    double deformMs = 0;
    io::writeNpyFrames(*out, frames, c.mesh.vertexCount(), dtype == "float32" ? io::NpyType::Float32 : io::NpyType::Float64,
                       [&](std::int64_t i, Eigen::MatrixXd& frame) {
                         const double t = frames == 1 ? 0.0 : duration * static_cast<double>(i) / static_cast<double>(frames - 1);
                         const auto start = std::chrono::steady_clock::now();
                         session.deform(c.animation->sample(t, duration, loop), frame);
                         deformMs += millisecondsSince(start);
                       });
    std::cout << "wrote " << *out << ": " << frames << " frames x " << c.mesh.vertexCount() << " vertices x 3 ("
              << dtype << ") over " << duration << " s; FK + deform " << std::fixed << std::setprecision(3)
              << deformMs / static_cast<double>(frames) << " ms per frame, " << millisecondsSince(started) / 1000.0
              << " s in all\n"
              << std::defaultfloat << std::setprecision(6);
  } else if (auto dir = args.value("out-dir")) {
    const long long frames = frameCount(args, 30, 1);
    const double msPerFrame = writeFrames(session, duration, frames, loop, *dir);
    std::cout << "wrote " << frames << " frames over " << duration << " s to " << *dir << " (FK + deform " << std::fixed
              << std::setprecision(3) << msPerFrame << " ms per frame)\n"
              << std::defaultfloat << std::setprecision(6);
  } else {
    const double t = timeArgument(args, duration);
    session.deform(c.animation->sample(t, duration, loop), V);
    io::writeObj(args.required("out"), V, c.mesh.F);
    std::cout << "wrote " << args.required("out") << " at t = " << t << " s of " << duration << " s\n";
  }
  printDeformStatistics(session);
  return 0;
}

int cmdUnpose(const Arguments& args, PluginManager& plugins) {
  const fs::path dir = args.required("out-dir");
  checkOutputOptions(args);
  Session session(plugins.registry(), characterArgument(args, plugins));
  const std::string deformer = args.value("deformer", "context");
  plugins.registry().deformers.parameters(deformer, args.all("param"), "deformer");
  prepareWeights(session, args, "solver-param");
  bindDeformer(session, {deformer, args.all("param")});
  printDeformerSummary(session, deformer);
  const auto unposed = session.unposedExamples();
  if (unposed.empty()) throw Error("deformer '" + deformer + "' does not unpose examples");
  io::OutputFolder folder(dir, "eg", "_unposed.obj");  // example names are eg*
  for (std::size_t j = 0; j < unposed.size(); ++j)
    folder.write(session.character().examples[j].name + "_unposed.obj",
                 [&](std::ostream& out) { io::writeObj(out, unposed[j], session.character().mesh.F); });
  folder.commit();
  for (std::size_t j = 0; j < unposed.size(); ++j) {
    const double rms = std::sqrt((unposed[j] - session.character().mesh.V).rowwise().squaredNorm().mean());
    std::cout << "wrote " << (dir / (session.character().examples[j].name + "_unposed.obj")).string()
              << " (RMS distance to the rest shape " << rms << ")\n";
  }
  return 0;
}

// Frame times of an export: --frames N evenly over the duration; by default the
// animation's own keys (the course's reference frames, a clip's key times), so a
// viewer interpolating between them plays exactly the framework's animation.
std::vector<double> frameTimes(const Arguments& args, const Animation& animation, double duration) {
  std::vector<double> times;
  if (!args.has("frames")) {
    if (const PoseClip* clip = animation.clip()) {
      const double scale = clip->duration() > 0 ? duration / clip->duration() : 0.0;
      for (double t : clip->keyTimes()) times.push_back(t * scale);
    } else {
      const int L = animation.frameCount();
      for (int l = 0; l < L; ++l) times.push_back(L == 1 ? 0.0 : duration * l / (L - 1));
    }
    if (times.size() >= 2) return times;
    times.clear();
  }
  const long long frames = frameCount(args, 2, 2);
  for (long long i = 0; i < frames; ++i)
    times.push_back(duration * static_cast<double>(i) / static_cast<double>(frames - 1));
  return times;
}

int cmdExport(const Arguments& args, PluginManager& plugins) {
  const fs::path out = args.required("out");
  checkOutputOptions(args);
  const CharacterWriterInfo& writerInfo = writerFor(plugins.registry(), out);
  const std::string deformer = args.value("deformer", "lbs");
  const std::string as = args.value("as", deformer == "lbs" ? "skinned" : "morph");
  if (as != "skinned" && as != "morph") throw Error("--as " + as + ": expected skinned or morph");
  if (as == "skinned" && deformer != "lbs")
    throw Error("--as skinned writes a rig that viewers play with LBS; use --as morph to bake '" + deformer + "'");
  plugins.registry().deformers.parameters(deformer, args.all("param"), "deformer");
  Session session(plugins.registry(), characterArgument(args, plugins));
  const Character& c = session.character();
  const double duration = animationDuration(args, animationOf(c));
  prepareWeights(session, args, "solver-param");
  CharacterExport what{c, session.weights(), frameTimes(args, *c.animation, duration), {}, {},
                       as == "skinned" ? "lbs" : deformer};
  for (double t : what.times) what.poses.push_back(c.animation->sample(t, duration));
  if (as == "morph") {
    bindDeformer(session, {deformer, args.all("param")});
    printDeformerSummary(session, deformer);
    Eigen::MatrixXd V;
    for (const auto& pose : what.poses) {
      session.deform(pose, V);
      what.frames.push_back(V);
    }
  }
  auto writer = writerInfo.create(writerInfo.defaults());
  writer->write(out, what);
  std::cout << "wrote " << out.string() << ": " << what.times.size() << " frames over " << formatNumber(duration)
            << " s as " << (as == "skinned" ? "a skinned rig (mesh, skeleton, weights, joint animation)"
                                            : "morph targets baked from '" + deformer + "'")
            << " with " << writerInfo.name << '\n';
  return 0;
}

// The course folder layout of a character: rest.obj, rest.skel, pose.dmat and
// rootpos.dmat sampled at --rate reference frames per second (default 30), and
// W.dmat when the character has weights. The course format has one world
// translation and rotations about the bones' heads; what it cannot hold (other
// joints that translate, joints that scale, several roots that move apart) is
// left out and measured.
int cmdConvert(const Arguments& args, PluginManager& plugins) {
  const fs::path dir = args.required("out-dir");
  checkOutputOptions(args);
  Character c = characterArgument(args, plugins);
  const double rate = args.number("rate", 30.0);
  if (!(rate > 0)) throw Error("--rate must be positive");
  // --subdivide N: N levels of midpoint subdivision (about 4^N times the
  // vertices), with the reference handles, weights and examples carried over:
  // a large character for benchmarks and interactive tests.
  const int levels = static_cast<int>(args.integer("subdivide", 0, 0, 6));
  std::optional<Eigen::VectorXi> handles;
  if (fs::exists(c.handlesPath())) handles = loadHandles(c.handlesPath(), c.mesh.vertexCount(), c.skeleton.boneCount());
  if (levels > 0) {
    Eigen::VectorXi h = handles.value_or(Eigen::VectorXi::Constant(c.mesh.vertexCount(), -1));
    c = subdivideCharacter(c, levels, &h);
    if (handles) handles = h;
  }
  fs::create_directories(dir);
  io::writeObj(dir / "rest.obj", c.mesh.V, c.mesh.F);
  if (handles) {
    io::writeDmat(dir / "handles.dmat", Eigen::MatrixXi(*handles));
    std::cout << "wrote handles.dmat\n";
  }
  for (const ExamplePose& example : c.examples) {
    io::writeObj(dir / (example.name + ".obj"), example.V, c.mesh.F);
    Eigen::MatrixXd Q(c.skeleton.boneCount(), 4);
    for (int b = 0; b < c.skeleton.boneCount(); ++b) Q.row(b) = quaternionToXYZW(example.pose.local[b]).transpose();
    io::writeDmat(dir / (example.name + ".dmat"), Q);
  }
  if (!c.examples.empty()) std::cout << "wrote " << c.examples.size() << " example shapes and poses\n";
  io::writeSkel(dir / "rest.skel", c.skeleton);
  std::cout << "wrote " << (dir / "rest.obj").string() << " (" << c.mesh.vertexCount() << " vertices) and rest.skel ("
            << c.skeleton.boneCount() << " bones)\n";
  if (c.weights) {
    io::writeDmat(dir / "W.dmat", *c.weights);
    std::cout << "wrote W.dmat (the character's weights; --solver file uses them)\n";
  }
  if (!c.animation) {
    std::cout << "no animation to convert\n";
    return 0;
  }
  const int K = c.skeleton.boneCount();
  const double duration = c.animation->defaultDuration();
  const long long L = std::max<long long>(2, static_cast<long long>(std::llround(duration * rate)) + 1);
  const int root = c.skeleton.primaryRoot();
  Eigen::MatrixXd Q(K * L, 4), rootpos(L, 3);
  double lost = 0;  // largest joint displacement the course format cannot hold
  const double tolerance = 1e-6 * boundingBoxDiagonal(c.mesh.V);  // float32 noise of imported files
  std::set<std::string> dropped;
  Eigen::MatrixXd exactHeads, exactTails, heads, tails;
  for (long long l = 0; l < L; ++l) {
    const double t = duration * static_cast<double>(l) / static_cast<double>(L - 1);
    const PoseParameters exact = c.animation->sample(t, duration);
    PoseParameters course = PoseParameters::rest(K);
    course.local = exact.local;
    if (!exact.translation.empty()) course.worldTranslation = exact.translation[root];
    for (int b = 0; b < K; ++b) {
      if (!exact.translation.empty() && b != root && exact.translation[b].norm() > tolerance)
        dropped.insert(c.skeleton.parent(b) < 0 ? "roots other than bone " + std::to_string(root) + " move"
                                                 : "joints translate");
      Q.row(l * K + b) = quaternionToXYZW(exact.local[b]).transpose();
    }
    if (exact.hasStretch(1e-6)) dropped.insert("joints scale");
    rootpos.row(l) = (c.skeleton.heads().row(root).transpose() + course.worldTranslation).transpose();
    posedBones(c.skeleton, forwardKinematics(c.skeleton, exact), exactHeads, exactTails);
    posedBones(c.skeleton, forwardKinematics(c.skeleton, course), heads, tails);
    lost = std::max({lost, (heads - exactHeads).rowwise().norm().maxCoeff(),
                     (tails - exactTails).rowwise().norm().maxCoeff()});
  }
  io::writeDmat(dir / "pose.dmat", Q);
  io::writeDmat(dir / "rootpos.dmat", rootpos);
  std::cout << "wrote pose.dmat and rootpos.dmat: " << L << " reference frames over " << formatNumber(duration)
            << " s (" << formatNumber(rate) << " per second; play them with --duration " << formatNumber(duration)
            << ")\n";
  if (!dropped.empty() && lost > tolerance) {
    std::string what;
    for (const auto& d : dropped) what += (what.empty() ? "" : ", ") + d;
    std::cout << "cannot represent in the course format: " << what << "; left out (largest joint displacement lost: "
              << formatNumber(lost) << ", " << formatNumber(100.0 * lost / boundingBoxDiagonal(c.mesh.V))
              << "% of the mesh diagonal)\n";
  }
  return 0;
}

std::vector<std::string> commaList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) items.push_back(item);
  return items;
}

// Runs plot_evaluation.py on a report folder (installed in share/skinning, or
// in the source tree) with python3; returns the PNG files it wrote, or nothing
// when python3, matplotlib or the script is missing or fails.
std::vector<std::string> plotEvaluation(const fs::path& folder) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  fs::path script;
  for (const fs::path& candidate : {exe.parent_path() / ".." / "share" / "skinning" / "plot_evaluation.py",
                                    fs::path(SKINNING_SOURCE_DIR) / "docs" / "examples" / "python" / "plot_evaluation.py"})
    if (fs::exists(candidate, ec)) {
      script = candidate;
      break;
    }
  if (script.empty()) return {};
  const fs::path list = folder / ".plots.txt";
  // The python3 on PATH first, then the system's (a pyenv shim on PATH may lack matplotlib).
  for (const char* python : {"python3", "/usr/bin/python3"}) {
    const std::string command = std::string(python) + " '" + script.string() + "' '" + folder.string() + "' > '" +
                                list.string() + "' 2>/dev/null";
    const int status = std::system(command.c_str());
    std::vector<std::string> files;
    {
      std::ifstream in(list);
      for (std::string line; std::getline(in, line);)
        if (!line.empty()) files.push_back(line);
    }
    fs::remove(list, ec);
    if (status == 0) return files;
  }
  return {};
}

// skinning evaluate: the grid of evaluation.h, written as results.csv,
// results.json and report.md into --out-dir (each file atomically).
int cmdEvaluate(const Arguments& args, PluginManager& plugins, int argc, char** argv) {
  const fs::path out = args.required("out-dir");
  std::error_code made;
  fs::create_directories(out, made);  // an existing folder is fine; the check below names any problem
  io::checkWritableDirectory(out);
  // An experiment file first; flags given beside it override its values.
  evaluation::Plan plan;
  if (auto config = args.value("config")) plan = evaluation::readPlanFile(*config);
  if (!args.positional().empty()) plan.characters = args.positional();
  if (args.has("handles") || args.has("handles-param"))
    plan.handles = {args.value("handles", plan.handles.name), args.all("handles-param")};
  if (args.has("solver") || args.has("solver-param"))
    plan.solver = {args.value("solver", plan.solver.name), args.all("solver-param")};
  if (args.has("deformer") || plan.deformers.empty())
    plan.deformers = evaluation::parseMethodList(args.value("deformer", "lbs,dqs"));
  if (args.has("poses")) plan.poseSets = commaList(*args.value("poses"));
  if (auto bones = args.value("stress-bones")) {
    plan.stressBones.clear();
    if (*bones != "all")
      for (const auto& b : commaList(*bones)) {
        try {
          plan.stressBones.push_back(std::stoi(b));
        } catch (...) {
          throw Error("--stress-bones '" + *bones + "': expected all or bone numbers separated by commas");
        }
      }
  }
  plan.stressSteps = static_cast<int>(args.integer("stress-steps", plan.stressSteps, 2, 181));
  plan.workers = static_cast<int>(args.integer("workers", plan.workers, 0, 1024));
  // Finished cells are kept here until the report is written: a killed run resumes.
  plan.cacheDir = out / ".cells";
  plan.selfIntersections = plan.selfIntersections || args.has("self-intersections");
  if (args.has("fresh")) fs::remove_all(plan.cacheDir);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<evaluation::Row> rows =
      evaluation::run(plugins.registry(), plan, [](const std::string& m) { std::cout << "evaluate: " << m << std::endl; });
  const double seconds = millisecondsSince(start) / 1000.0;
  std::string command = "skinning";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  std::ostringstream report;
  report << "# Evaluation\n\nMade by `" << command << "` (skinning " << SKINNING_VERSION << ", " << rows.size()
         << " evaluated poses in " << formatNumber(seconds) << " s). Rerun the command to reproduce it (or `skinning "
            "evaluate --config experiment.json --out-dir DIR`: the same grid as a file, saved beside this report); "
            "every pose is a "
         << "row of `results.csv` (timings in `timings.csv`, both in `results.json`).\n\n"
         << evaluation::summaryTable(rows)
         << "\nMetrics: RMS and max distance to the ground truth (example shapes) in % of the rest bounding-box "
            "diagonal; volume ratio to rest (divergence theorem, closed meshes only, else empty); |one-ring area ratio "
            "- 1| (95th percentile and max over vertices); edge-length distortion |l/l0 - 1| per vertex; twist "
            "collapse (stress poses): the smallest cross-section at the stressed joint relative to rest (1: none, 0: "
            "collapsed to the axis); deform time of one frame, bind time of the cell.\n";
  io::writeFileAtomically(out / "experiment.json", evaluation::planToJson(plan));
  io::writeFileAtomically(out / "results.csv", evaluation::toCsv(rows));
  io::writeFileAtomically(out / "timings.csv", evaluation::timingsCsv(rows));
  io::writeFileAtomically(out / "results.json", evaluation::toJson(rows));
  io::writeFileAtomically(out / "report.md", report.str());
  std::error_code ignored;
  fs::remove_all(plan.cacheDir, ignored);
  if (!args.has("no-plots")) {
    // The plots come from matplotlib (plot_evaluation.py); without it the report says how to get them.
    const std::vector<std::string> plots = plotEvaluation(out);
    report << "\n## Plots\n\n";
    if (plots.empty())
      report << "No plots: they need python3 with matplotlib (`apt install python3-matplotlib`) and "
                "plot_evaluation.py (share/skinning/, or docs/examples/python/ in the source tree).\n";
    for (const auto& png : plots) report << "![" << png << "](" << png << ")\n";
    io::writeFileAtomically(out / "report.md", report.str());
  }
  std::cout << "wrote " << rows.size() << " rows to " << (out / "results.csv").string() << ", results.json and report.md in "
            << formatNumber(seconds) << " s\n";
  return 0;
}

// Runs the conformance suite (skinning-conformance, installed beside this
// program) on the given plugin files only: every contract of their interfaces,
// at the defaults and at every declared parameter corner. Weights for deformer
// tests come from the harmonic plugin on the default search path. gtest options
// (--gtest_filter=...) after `--` are passed on.
int cmdTestPlugin(const Arguments& args, PluginManager&) {
  if (args.positional().empty()) throw Error("name one or more plugin files (skinning_plugin_NAME.so)");
  std::string files;
  for (const auto& f : args.positional()) {
    std::error_code ec;
    if (!fs::is_regular_file(f, ec)) throw FileError(f, 0, "no such plugin file");
    files += (files.empty() ? "" : ":") + fs::absolute(f).string();
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path runner = exe.parent_path() / "skinning-conformance";
  if (ec || !fs::exists(runner))
    throw Error("skinning-conformance was not found beside " + exe.string() + " (build it or install the SDK)");
  ::setenv("SKINNING_CONFORMANCE_PLUGIN_FILES", files.c_str(), 1);
  std::vector<std::string> argvStrings = {runner.string()};
  for (const auto& option : args.all("gtest")) argvStrings.push_back("--gtest_" + option);
  std::vector<char*> argvPointers;
  for (auto& a : argvStrings) argvPointers.push_back(a.data());
  argvPointers.push_back(nullptr);
  std::cout.flush();
  ::execv(runner.c_str(), argvPointers.data());
  throw Error("cannot run " + runner.string() + ": " + std::strerror(errno));
}

int cmdDemo(const Arguments& args, PluginManager& plugins) {
  const fs::path dir = args.positional().empty() ? defaultCharacterPath() : fs::path(args.positional()[0]);
  const fs::path out = args.value("out-dir", "demo-output");
  io::checkWritableDirectory(out);
  const long long frames = frameCount(args, 24, 1);
  // A method that fails is reported and the demo goes on with the others; the
  // exit status says that something failed.
  std::vector<std::string> failed;
  auto report = [&](const std::string& what) {
    const std::string message = currentExceptionMessage();
    std::cout << "FAILED: " << message << '\n';
    std::cerr << "skinning demo: error: " << what << ": " << message << '\n';
    failed.push_back(what);
  };
  std::cout << "== skinning demo on " << fs::weakly_canonical(dir).string() << "\n\n-- plugins\n";
  cmdPlugins(args, plugins);
  Session session(plugins.registry(), loadCharacter(plugins.registry(), dir));
  const Character& c = session.character();
  std::cout << "\n-- character: " << c.mesh.vertexCount() << " vertices, " << c.mesh.faceCount() << " faces, "
            << c.skeleton.boneCount() << " bones, " << (c.animation ? c.animation->frameCount() : 0)
            << " reference frames, " << c.examples.size() << " example poses\n";
  animationOf(c);  // the demo plays the animation

  std::cout << "\n-- handles\n";
  const std::string selector = fs::exists(c.handlesPath()) ? "file" : "geometric";
  for (const auto& info : plugins.registry().handleSelectors.all()) {
    std::cout << "  " << std::left << std::setw(10) << info.name << std::right << std::flush;
    try {
      Session s(plugins.registry(), c);
      s.selectHandles({info.name, {}});
      std::cout << (s.handles().array() >= 0).count() << " handle vertices in " << std::fixed << std::setprecision(2)
                << s.handlesMilliseconds() << " ms\n"
                << std::defaultfloat << std::setprecision(6);
    } catch (...) {
      report("handle selector '" + info.name + "'");
    }
  }
  session.selectHandles({selector, {}});
  std::cout << "  using '" << selector << "'\n\n-- weights\n";
  {
    cli::ProgressPrinter progress("weights: harmonic");
    session.solveWeights({"harmonic", {}}, progress.callback());
  }
  std::cout << "  harmonic: " << std::fixed << std::setprecision(2) << session.weightsMilliseconds()
            << " ms, partition-of-unity error " << std::scientific << partitionOfUnityError(session.weights())
            << std::defaultfloat << std::setprecision(6) << '\n';
  printStatistics(session.weightSolver()->statistics(), "    ");
  fs::create_directories(out);
  io::writeDmat(out / "weights.dmat", session.weights());
  checkRoomForFrames(out, frames * static_cast<long long>(plugins.registry().deformers.all().size()), c.mesh);

  const double duration = c.animation->defaultDuration();
  std::cout << "\n-- deformers (" << frames << " frames over " << duration << " s, written to " << out.string()
            << ")\n";
  for (const auto& info : plugins.registry().deformers.all()) {
    if (info.capabilities.needsExamples && c.examples.empty()) {
      std::cout << "  " << std::left << std::setw(10) << info.name << std::right << "skipped (needs example poses)\n";
      continue;
    }
    std::cout << "  " << std::left << std::setw(10) << info.name << std::right << std::flush;
    try {
      bindDeformer(session, {info.name, {}});
      const double msPerFrame = writeFrames(session, duration, frames, false, out / info.name);
      std::cout << "bind " << std::fixed << std::setprecision(2) << session.bindMilliseconds() << " ms, "
                << std::setprecision(3) << msPerFrame << " ms per frame (FK + deform)\n"
                << std::defaultfloat << std::setprecision(6);
    } catch (...) {
      report("deformer '" + info.name + "'");
    }
  }
  if (!failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += (list.empty() ? "" : ", ") + f;
    throw Error(std::to_string(failed.size()) + " method(s) failed: " + list + " (the others ran; see above)");
  }
  std::cout << "\ndone: frames are OBJ files under " << out.string() << '\n';
  return 0;
}

const std::vector<std::string> kWeightOptions = {"handles", "handles-param", "solver", "solver-param", "weights",
                                                 "animation"};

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
       "skinning info DIR|MODEL [--animation N|NAME|all]",
       "counts of a character: vertices, faces, components, bones, roots, frames, clips, weights, handles per bone",
       {"animation"},
       {},
       cmdInfo},
      {"skeleton",
       "skinning skeleton DIR|MODEL [--animation N|NAME|all] [--duration D | --rate R] [--loop] [--mesh] (--time T --out joints.obj | --frames N "
       "--out-dir DIR)",
       "posed skeleton (joints as OBJ vertices, bones as 'l' lines; --mesh: cylinders and spheres)",
       {"duration", "rate", "time", "out", "frames", "out-dir", "animation"},
       {"loop", "mesh"},
       cmdSkeleton},
      {"handles",
       "skinning handles DIR|MODEL [--handles NAME] [--param k=v ...] [--compare-to NAME] [--out H.dmat]",
       "select handle vertices; per-bone counts or a comparison table (IoU, coverage)",
       {"handles", "param", "compare-to", "out", "animation"},
       {},
       cmdHandles},
      {"weights",
       "skinning weights DIR|MODEL [--handles NAME] [--handles-param k=v] [--solver NAME] [--param k=v ...] --out W.dmat "
       "[--binary]",
       "solve skinning weights and write them (#V x K .dmat; --binary: libigl's binary .dmat, read by --weights too)",
       {"handles", "handles-param", "solver", "param", "out", "animation"},
       {"binary"},
       cmdWeights},
      {"deform",
       "skinning deform DIR|MODEL [--animation N|NAME|all] [--handles NAME] [--solver NAME | --weights W.dmat] [--deformer NAME] [--param k=v ...]\n"
       "                ([--duration D | --rate R] [--loop] (--time T --out FILE.obj | --frames N --out-dir DIR |\n"
       "                --frames N --out FRAMES.npy [--dtype float64|float32]) | --pose POSE.dmat --out FILE.obj)\n"
       "  FRAMES.npy: every frame in one NumPy array (frames, vertices, 3), e.g. for numpy.load; float32 halves it\n"
       "  --duration: total seconds (default: 30 reference frames per second, at least 2 s); --rate: reference frames "
       "per second",
       "deform the mesh along the animation or to one pose",
       concat(kWeightOptions, {"deformer", "param", "duration", "rate", "time", "out", "frames", "out-dir", "pose", "dtype"}),
       {"loop"},
       cmdDeform},
      {"unpose",
       "skinning unpose DIR [--handles NAME] [--solver NAME | --weights W.dmat] [--deformer context] [--param "
       "mode=...] --out-dir DIR",
       "write the unposed example shapes of a deformer that learns from examples",
       concat(kWeightOptions, {"deformer", "param", "out-dir"}),
       {},
       cmdUnpose},
      {"export",
       "skinning export DIR|MODEL [--animation N|NAME|all] [--handles NAME] [--solver NAME | --weights W.dmat]\n"
       "                [--deformer NAME] [--param k=v ...] --out anim.glb [--as skinned|morph] [--frames N]\n"
       "                [--duration D | --rate R]\n"
       "  frames: the animation's own keys, or --frames N evenly over the duration\n"
       "  --as skinned (default for lbs): mesh, skeleton, weights and joint animation, played by any glTF viewer;\n"
       "  --as morph (default for other deformers): every frame baked as a morph target keyed in time",
       "write the character and its animation for other tools (glTF)",
       concat(kWeightOptions, {"deformer", "param", "out", "as", "frames", "duration", "rate"}),
       {},
       cmdExport},
      {"convert",
       "skinning convert MODEL|DIR [--animation N|NAME|all] --out-dir DIR [--rate R] [--subdivide N]",
       "write an imported character in the course folder layout (rest.obj, rest.skel, pose.dmat, ...); says what "
       "the layout cannot hold",
       {"animation", "out-dir", "rate", "subdivide"},
       {},
       cmdConvert},
      {"evaluate",
       "skinning evaluate [--config EXPERIMENT.json] DIR|MODEL... [--handles NAME] [--solver NAME]\n"
       "                  [--deformer \"lbs,dqs,lbs(max-influences=4),...\"]\n"
       "                  [--poses animation,stress,examples,loo,reference] [--stress-bones all|K,K] [--stress-steps N]\n"
       "                  [--workers N (default: every core)] [--fresh] --out-dir DIR\n"
       "  --config: the grid as a JSON file (docs/evaluation.md); flags beside it override its values;\n"
       "  a deformer may appear several times with different parameters in parentheses, each its own cell;\n"
       "  a killed run resumes: finished cells are kept in DIR/.cells until the report is written (--fresh: ignore them)\n"
       "  plots (PNG, embedded in report.md) with python3-matplotlib unless --no-plots;\n"
       "  --self-intersections counts self-intersecting triangles per pose (CGAL, slower)\n"
       "  a grid of deformers over characters and pose sets, measured (distance to truth, volume, area and edge\n"
       "  distortion, twist collapse); writes results.csv (independent of --workers), timings.csv, results.json, report.md",
       "measure and compare deformers over characters and poses",
       {"config", "handles", "handles-param", "solver", "solver-param", "deformer", "poses", "stress-bones", "stress-steps",
        "workers", "out-dir"},
       {"fresh", "no-plots", "self-intersections"},
       nullptr},
      {"test-plugin",
       "skinning test-plugin PLUGIN.so... [--gtest filter=PATTERN ...]\n"
       "  --gtest k=v is passed to the gtest runner as --gtest_k=v (e.g. --gtest filter=*Deformer*)",
       "run the conformance suite on plugin files (every interface contract, defaults and parameter corners)",
       {"gtest"},
       {},
       cmdTestPlugin},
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
  std::cout << "\n'skinning COMMAND --help' shows a command's options; every command takes --threads N (default: "
               "every core). Plugins are searched in "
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
  // Exceeding a file-size limit (ulimit -f) is a failed write, not a killed process.
  std::signal(SIGXFSZ, SIG_IGN);
  // The plugins outlive everything they made, including the exception being
  // reported below (its code may live in a plugin library).
  PluginManager plugins;
  try {
    // --threads N is every command's: the per-frame kernels and the binds use
    // up to N threads (0 or absent: every core); results do not depend on N.
    std::vector<std::string> valueOptions = it->valueOptions;
    valueOptions.push_back("threads");
    Arguments args(argc, argv, 2, valueOptions, it->flags);
    if (args.helpRequested()) {
      std::cout << "usage: " << it->usage << " [--threads N]\n\n" << it->summary << '\n';
      return 0;
    }
    if (args.has("threads")) setThreadCount(static_cast<int>(args.integer("threads", 0, 0, 1024)));
    plugins.loadDefaultPaths();
    if (name == "evaluate") return cmdEvaluate(args, plugins, argc, argv);
    return it->run(args, plugins);
  } catch (...) {
    std::cout.flush();
    std::cerr << "skinning " << name << ": error: " << currentExceptionMessage() << '\n';
    return 1;
  }
}
