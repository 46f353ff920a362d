// skinning deform: the character deformed along its animation or to one pose.
#include <chrono>
#include <iomanip>
#include <iostream>

#include "../common.h"
#include "skinning/error.h"
#include "skinning/frame_export.h"
#include "skinning/io/npy.h"
#include "skinning/io/obj.h"

namespace fs = std::filesystem;

namespace skinning::cli {
namespace {

int cmdDeform(const Arguments& args, PluginManager& plugins) {
  checkOutputOptions(args);
  if (args.has("pose")) {
    if (args.has("out-dir") || args.has("time") || args.has("frames"))
      throw Error("--pose writes one shape to --out; --time, --frames and --out-dir do not apply");
    args.required("out");
  } else {
    checkFrameOptions(args);
  }
  const auto bench = workbenchArgument(args, plugins);
  const MethodSet setup = setupArgument(*bench, args, "solver-param");
  const Character& c = bench->character();
  double duration = 0;
  if (!args.has("pose")) {
    duration = animationDuration(args, animationOf(c, "use --pose FILE"));
    if (!args.has("out-dir")) timeArgument(args, *c.animation, duration);  // checked before the solve
  }
  const PoseParameters pose = args.has("pose") ? loadPose(c.skeleton, args.required("pose")) : PoseParameters();
  const auto sessionPointer = weightedSession(*bench, args, setup);
  Session& session = *sessionPointer;
  bindDeformer(session, setup.deformer);
  Eigen::MatrixXd V;
  if (auto posePath = args.value("pose")) {
    session.deform(pose, V);
    io::writeObj(args.required("out"), V, c.mesh.F);
    std::cout << "wrote " << args.required("out") << " deformed to the pose in " << *posePath << '\n';
    printFrameStatistics(session);
    return 0;
  }
  const bool loop = args.has("loop");
  if (auto out = args.value("out"); out && fs::path(*out).extension() == ".npy") {
    // Every frame in one binary array (frames, #V, 3), C order: numpy.load(path).
    const long long frames = frameCount(args, 30, 1);
    const std::string dtype = args.value("dtype", "float64");
    if (dtype != "float64" && dtype != "float32")
      throw Error("--dtype must be float64 or float32, got '" + dtype + "'");
    const std::vector<double> times = evenTimes(frames, duration);
    const auto started = std::chrono::steady_clock::now();
    double deformMs = 0;
    // float32: each frame deformed in single precision straight into the file's buffer.
    const auto deformFrame = [&](std::int64_t i, auto&& frame) {
      const auto start = std::chrono::steady_clock::now();
      session.deform(c.animation->sample(times[static_cast<std::size_t>(i)], duration, loop), frame);
      deformMs += millisecondsSince(start);
    };
    if (dtype == "float32")
      io::writeNpyFramesFloat(*out, frames, c.mesh.vertexCount(), deformFrame);
    else
      io::writeNpyFrames(*out, frames, c.mesh.vertexCount(), io::NpyType::Float64, deformFrame);
    std::cout << "wrote " << *out << ": " << frames << " frames x " << c.mesh.vertexCount() << " vertices x 3 ("
              << dtype << ") over " << duration << " s; FK + deform " << std::fixed << std::setprecision(3)
              << deformMs / static_cast<double>(frames) << " ms per frame, " << millisecondsSince(started) / 1000.0
              << " s in all\n"
              << std::defaultfloat << std::setprecision(6);
  } else if (auto dir = args.value("out-dir")) {
    const long long frames = frameCount(args, 30, 1);
    checkRoomForFrames(*dir, frames, c.mesh);
    std::vector<PoseParameters> poses;
    for (double t : evenTimes(frames, duration)) poses.push_back(c.animation->sample(t, duration, loop));
    int removed = 0;
    const double msPerFrame = writeObjFrames(session, *dir, poses, &removed);
    reportStaleFrames(removed, "frame_", *dir);
    std::cout << "wrote " << frames << " frames over " << duration << " s to " << *dir << " (FK + deform " << std::fixed
              << std::setprecision(3) << msPerFrame << " ms per frame)\n"
              << std::defaultfloat << std::setprecision(6);
  } else {
    const double t = timeArgument(args, *c.animation, duration);
    session.deform(c.animation->sample(t, duration, loop), V);
    io::writeObj(args.required("out"), V, c.mesh.F);
    std::cout << "wrote " << args.required("out") << " at t = " << formatTime(t) << " s of " << formatTime(duration)
              << " s\n";
  }
  printFrameStatistics(session);
  return 0;
}

}  // namespace

Command deformCommand() {
  return {
      "deform",
      "skinning deform DIR|MODEL [--animation N|NAME|all] [--handles NAME] [--solver NAME | --weights W.dmat] "
      "[--deformer NAME] [--param k=v ...]\n"
      "                ([--duration D | --rate R] [--loop] (--time T --out FILE.obj | --frames N --out-dir DIR |\n"
      "                --frames N --out FRAMES.npy [--dtype float64|float32]) | --pose POSE.dmat --out FILE.obj)\n"
      "  FRAMES.npy: every frame in one NumPy array (frames, vertices, 3), e.g. for numpy.load; float32 halves it\n"
      "  and deforms each frame in single precision straight into the file's buffer (lbs and dqs: add\n"
      "  --param precision=float32 for their float kernels)\n"
      "  --duration: total seconds (default: 30 reference frames per second, at least 2 s); --rate: reference frames "
      "per second",
      "deform the mesh along the animation or to one pose",
      concat(kWeightOptions,
             {"deformer", "param", "duration", "rate", "time", "out", "frames", "out-dir", "pose", "dtype"}),
      {"loop"},
      cmdDeform};
}

}  // namespace skinning::cli
