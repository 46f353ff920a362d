#include "common.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "progress.h"
#include "skinning/error.h"
#include "skinning/io/dmat.h"
#include "skinning/io/number_parsing.h"
#include "skinning/io/output_file.h"

namespace fs = std::filesystem;

namespace skinning::cli {

const std::vector<std::string> kWeightOptions = {"handles",      "handles-param", "solver",
                                                 "solver-param", "weights",       "animation"};

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

void printStatistics(const Statistics& stats, const std::string& indent) {
  const auto flags = std::cout.flags();
  const auto precision = std::cout.precision(6);
  std::cout << std::defaultfloat << std::setprecision(6);
  for (const auto& [name, value] : stats) std::cout << indent << name << ": " << value << '\n';
  std::cout.flags(flags);
  std::cout.precision(precision);
}

std::string formatTime(double seconds) { return io::exactText(seconds); }

std::string formatNumber(double x) {
  std::ostringstream out;
  out << std::setprecision(6) << x;
  return out.str();
}

void checkOutputOptions(const Arguments& args) {
  if (args.has("out") && args.has("out-dir")) throw Error("give --out FILE or --out-dir DIR, not both");
  if (auto out = args.value("out")) io::checkWritableFile(*out);
  if (auto dir = args.value("out-dir")) io::checkWritableDirectory(*dir);
}

void checkFrameOptions(const Arguments& args) {
  if (!args.has("out") && !args.has("out-dir")) throw Error("give --out FILE (one instant) or --out-dir DIR (frames)");
  if (args.has("out-dir") && args.has("time")) throw Error("--time applies to --out; --out-dir writes --frames frames");
  const bool npy = args.has("out") && fs::path(args.value("out", "")).extension() == ".npy";
  if (args.has("out") && args.has("frames") && !npy)
    throw Error("--frames applies to --out-dir and to --out FRAMES.npy; --out FILE.obj writes one instant");
  if (npy && args.has("time")) throw Error("--out FRAMES.npy writes --frames frames; --time does not apply");
  if (args.has("dtype") && !npy) throw Error("--dtype applies to --out FRAMES.npy");
}

long long frameCount(const Arguments& args, long long fallback, long long minimum) {
  return args.integer("frames", fallback, minimum, kMaxFrames);
}

void checkRoomForFrames(const fs::path& dir, long long frames, const Mesh& mesh) {
  // The writer needs about 60 bytes a vertex and 25 a face.
  const double bytes = static_cast<double>(frames) *
                       (60.0 * static_cast<double>(mesh.vertexCount()) + 25.0 * static_cast<double>(mesh.faceCount()));
  const long long available = io::availableBytes(dir);
  if (available >= 0 && bytes > static_cast<double>(available))
    throw Error(dir.string() + ": " + std::to_string(frames) + " frames need about " + formatNumber(bytes / 1e6) +
                " MB, only " + formatNumber(static_cast<double>(available) / 1e6) + " MB are free there");
}

void reportStaleFrames(int removed, const std::string& prefix, const fs::path& dir) {
  if (removed)
    std::cout << "removed " << removed << " " << prefix << "*.obj files of an earlier run from " << dir.string()
              << '\n';
}

std::string datasetArgument(const Arguments& args) {
  if (args.positional().size() != 1) throw Error("expected exactly one character: a dataset folder or a file");
  return args.positional()[0];
}

Character characterArgument(const Arguments& args, const PluginManager& plugins) {
  return loadCharacter(plugins.registry(), datasetArgument(args), args.value("animation", ""));
}

std::shared_ptr<Workbench> workbenchArgument(const Arguments& args, const PluginManager& plugins) {
  return Workbench::create(plugins.registry(), std::make_shared<const Character>(characterArgument(args, plugins)));
}

const Animation& animationOf(const Character& c, const std::string& alternative) {
  if (!c.animation)
    throw Error(c.directory.string() + " has no animation (no pose.dmat, or no clip in the file)" +
                (alternative.empty() ? std::string() : "; " + alternative));
  return *c.animation;
}

double animationDuration(const Arguments& args, const Animation& animation) {
  if (args.has("duration") && args.has("rate")) throw Error("give --duration or --rate, not both");
  if (args.has("rate")) {
    const double rate = args.number("rate", 30.0);
    if (!(rate > 0)) throw Error("--rate must be positive");
    const double D = animation.durationForFrameRate(rate);
    if (!(D > 0))
      throw Error("--rate " + formatNumber(rate) + " gives a duration of " + formatTime(D) + " s for " +
                  std::to_string(animation.frameCount()) + " reference frames; it must be positive");
    return D;
  }
  const double D = args.number("duration", animation.defaultDuration());
  if (!(D > 0)) throw Error("--duration must be positive");
  return D;
}

double timeArgument(const Arguments& args, const Animation& animation, double duration) {
  const double t = args.number("time", 0.0);
  const double precision = animation.timePrecision(duration);
  if (t < -precision || t > duration + precision)
    throw Error("--time " + formatTime(t) + " is outside the animation, which lasts [0, " + formatTime(duration) +
                "] s" +
                (precision > 0 ? " (times within " + formatNumber(precision) + " s of its keys are the same key)"
                               : std::string()));
  return std::clamp(t, 0.0, duration);
}

std::vector<double> evenTimes(long long frames, double duration) {
  std::vector<double> times;
  for (long long i = 0; i < frames; ++i)
    times.push_back(frames == 1 ? 0.0 : duration * static_cast<double>(i) / static_cast<double>(frames - 1));
  return times;
}

MethodSet setupArgument(const Workbench& bench, const Arguments& args, const std::string& solverParamOption,
                        const std::string& deformerFallback) {
  // `weights` has no deformer: its --param are the solver's.
  const bool paramIsTheDeformers = solverParamOption != "param";
  MethodSet requested{
      {args.value("handles", ""), args.all("handles-param")},
      {args.value("solver", ""), args.has("weights") ? std::vector<std::string>{} : args.all(solverParamOption)},
      {args.value("deformer", deformerFallback), paramIsTheDeformers ? args.all("param") : std::vector<std::string>{}}};
  return bench.resolve(requested);
}

namespace {
double partitionOfUnityError(const Eigen::MatrixXd& W) {
  return W.rows() == 0 ? 0.0 : (W.rowwise().sum().array() - 1.0).abs().maxCoeff();
}
}  // namespace

std::unique_ptr<Session> weightedSession(Workbench& bench, const Arguments& args, const MethodSet& setup) {
  std::unique_ptr<Session> session = bench.session();
  if (!setup.handles.name.empty()) {
    ProgressPrinter progress("handles: " + setup.handles.name);  // selectors report no stages: the time alone
    session->selectHandles(setup.handles);
  }
  if (auto file = args.value("weights")) {
    session->setWeights(io::readDmat(*file));
    std::cout << "weights: read " << *file << '\n';
    return session;
  }
  {
    ProgressPrinter progress("weights: " + setup.solver.name);
    session->solveWeights(setup.solver, progress.callback());
  }
  std::cout << "weights: " << setup.solver.name << " in " << std::fixed << std::setprecision(1)
            << session->weightsMilliseconds() << " ms, partition-of-unity error " << std::scientific
            << std::setprecision(2) << partitionOfUnityError(session->weights()) << std::defaultfloat
            << std::setprecision(6) << '\n';
  printStatistics(session->weightsResult().statistics);
  return session;
}

void bindDeformer(Session& session, const MethodChoice& method) {
  {
    ProgressPrinter progress("bind: " + method.name);
    session.bindDeformer(method, progress.callback());
  }
  std::cout << "deformer: " << method.name << " bound in " << std::fixed << std::setprecision(1)
            << session.bindMilliseconds() << " ms\n"
            << std::defaultfloat << std::setprecision(6);
  printStatistics(session.deformer().statistics());
}

void printFrameStatistics(Session& session) {
  const auto& names = session.deformerInfo()->capabilities.frameStatistics;
  if (names.empty()) return;
  Statistics frame;
  for (const auto& [name, value] : session.deformer().statistics())
    if (std::find(names.begin(), names.end(), name) != names.end()) frame.emplace_back(name, value);
  if (frame.empty()) return;
  std::cout << "deformer statistics after the last frame:\n";
  printStatistics(frame);
}

}  // namespace skinning::cli
