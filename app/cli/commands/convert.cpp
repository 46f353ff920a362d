// skinning convert: see the usage below.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>

#include "../common.h"
#include "skinning/course_layout.h"
#include "skinning/error.h"
#include "skinning/geometry/subdivision.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"
#include "skinning/io/skeleton_io.h"

namespace fs = std::filesystem;

namespace skinning::cli {
namespace {

// The course folder layout of a character (course_layout.h): rest.obj,
// rest.skel, pose.dmat, rootpos.dmat and times.dmat (an imported clip at its own
// key times, or --rate R frames per second, default 30 for course animations),
// and W.dmat when the character has weights; says what the layout cannot hold.
int cmdConvert(const Arguments& args, PluginManager& plugins) {
  const fs::path dir = args.required("out-dir");
  checkOutputOptions(args);
  const Character full = characterArgument(args, plugins);
  const double rate = args.number("rate", 30.0);
  if (!(rate > 0)) throw Error("--rate must be positive");
  // --subdivide N: N levels of midpoint subdivision (about 4^N times the
  // vertices), with the reference handles, weights and examples carried over:
  // a large character for benchmarks and interactive tests.
  const int levels = static_cast<int>(args.integer("subdivide", 0, 0, 6));
  std::optional<Eigen::VectorXi> handles;
  if (fs::exists(full.handlesPath()))
    handles = loadHandles(full.handlesPath(), full.mesh.vertexCount(), full.skeleton.boneCount());
  std::optional<CourseLayout> layout;
  const PoseClip* clip = full.animation ? full.animation->clip() : nullptr;
  const bool atKeys = clip && !args.has("rate");
  if (full.animation) {
    const double duration = full.animation->defaultDuration();
    const long long L = std::max<long long>(2, static_cast<long long>(std::llround(duration * rate)) + 1);
    layout = courseLayout(full, atKeys ? clip->keyTimes() : evenTimes(L, duration), handles ? &*handles : nullptr);
  }
  Character c = layout ? layout->character : full;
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
            << c.skeleton.boneCount() << " bones";
  if (c.skeleton.boneCount() < full.skeleton.boneCount())
    std::cout << "; " << full.skeleton.boneCount() - c.skeleton.boneCount()
              << " weightless single-child roots folded into the root transform";
  std::cout << ")\n";
  if (c.weights) {
    io::writeDmat(dir / "W.dmat", *c.weights);
    std::cout << "wrote W.dmat (the character's weights; --solver file uses them)\n";
  }
  if (!layout) {
    std::cout << "no animation to convert\n";
    return 0;
  }
  io::writeDmat(dir / "pose.dmat", layout->rotations);
  io::writeDmat(dir / "rootpos.dmat", layout->rootPositions);
  io::writeDmat(dir / "times.dmat", layout->times);
  std::cout << "wrote pose.dmat, rootpos.dmat and times.dmat: " << layout->times.rows() << " reference frames over "
            << formatTime(full.animation->defaultDuration()) << " s ("
            << (atKeys ? std::string("the clip's key times") : formatNumber(rate) + " per second")
            << "; every command plays them at these times)\n";
  if (!layout->lostWhat.empty()) {
    std::string what;
    for (const auto& d : layout->lostWhat) what += (what.empty() ? "" : ", ") + d;
    std::cout << "cannot represent in the course format: " << what
              << "; left out (largest joint displacement lost: " << formatNumber(layout->lost) << ", "
              << formatNumber(100.0 * layout->lost / boundingBoxDiagonal(c.mesh.V)) << "% of the mesh diagonal)\n";
  }
  return 0;
}

}  // namespace

Command convertCommand() {
  return {"convert",
          "skinning convert MODEL|DIR [--animation N|NAME|all|together] --out-dir DIR [--rate R] [--subdivide N]\n"
          "  frames: an imported clip's own key times (times.dmat keeps them), or --rate R per second",
          "write an imported character in the course folder layout (rest.obj, rest.skel, pose.dmat, ...); says what "
          "the layout cannot hold",
          {"animation", "out-dir", "rate", "subdivide"},
          {},
          cmdConvert};
}

}  // namespace skinning::cli
