#pragma once
// What the `skinning` commands share: the command descriptor, the options that
// choose methods, and the checks and printing every command does the same way.
// Each command lives in commands/<name>.cpp and is listed in main.cpp.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "arguments.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/workbench.h"

namespace skinning::cli {

// One subcommand: `skinning NAME ...`.
struct Command {
  std::string name;
  std::string usage;
  std::string summary;
  std::vector<std::string> valueOptions;
  std::vector<std::string> flags;
  int (*run)(const Arguments& args, PluginManager& plugins);
};

// More frames than any animation needs; a typo such as --frames 1000000000 is an
// error instead of a full disk.
inline constexpr long long kMaxFrames = 100000;

// The options that choose handles and weights (every command that needs weights).
extern const std::vector<std::string> kWeightOptions;
std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b);

void printStatistics(const Statistics& stats, const std::string& indent = "  ");
std::string formatNumber(double x);  // 6 significant digits
// Animation times and durations in messages: the shortest text that reads back
// to the same double (io::exactText), so two times that differ never print alike.
std::string formatTime(double seconds);

// Output options are checked before any work: --out must be a file that can be
// written, --out-dir a folder that can be written or created, and only one of them.
void checkOutputOptions(const Arguments& args);
// Options that only apply to one output form are refused with the other, instead
// of being silently ignored (deform, skeleton).
void checkFrameOptions(const Arguments& args);
long long frameCount(const Arguments& args, long long fallback, long long minimum);
// Refuses to start writing `frames` OBJ files of the mesh when the file system
// holding `dir` clearly has no room for them.
void checkRoomForFrames(const std::filesystem::path& dir, long long frames, const Mesh& mesh);

// Prints how many PREFIX*.obj files of an earlier run writing frames into `dir` removed.
void reportStaleFrames(int removed, const std::string& prefix, const std::filesystem::path& dir);

// The one positional argument: a dataset folder or a file.
std::string datasetArgument(const Arguments& args);
// The character named on the command line: a course folder or a file, with the
// clip chosen by --animation N|NAME|all.
Character characterArgument(const Arguments& args, const PluginManager& plugins);
// The same on a workbench of its own.
std::shared_ptr<Workbench> workbenchArgument(const Arguments& args, const PluginManager& plugins);

// A character without any animation cannot be played: Error naming the file,
// and `alternative` (e.g. "use --pose FILE") where the command has one.
const Animation& animationOf(const Character& c, const std::string& alternative = "");
// --duration D, or --rate R (reference frames per second), else the default.
double animationDuration(const Arguments& args, const Animation& animation);
// --time T, which must lie in the animation's [0, D].
double timeArgument(const Arguments& args, const Animation& animation, double duration);
// `frames` evenly spaced instants of [0, duration] (0 alone for one frame).
std::vector<double> evenTimes(long long frames, double duration);

// The methods of the command line, resolved with the workbench's defaults and
// checked before any work: --handles (+ --handles-param), --solver (+ the
// solver's parameter option, --solver-param or --param), --deformer (+ --param;
// `deformerFallback` for a command whose default deformer is its own, else the
// workbench's default).
MethodSet setupArgument(const Workbench& bench, const Arguments& args, const std::string& solverParamOption,
                        const std::string& deformerFallback = "");
// A session with the setup's handles and the weights of --weights FILE or of the
// setup's solver, reporting what it did.
std::unique_ptr<Session> weightedSession(Workbench& bench, const Arguments& args, const MethodSet& setup);
// Binds the deformer (progress of a long bind on the terminal) and prints its
// bind time and statistics.
void bindDeformer(Session& session, const MethodChoice& method);
// The statistics the deformer declares it updates per frame
// (Capabilities::frameStatistics), after the last frame.
void printFrameStatistics(Session& session);

}  // namespace skinning::cli
