// skinning convert: see the usage below.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <set>

#include "../common.h"
#include "skinning/error.h"
#include "skinning/geometry/subdivision.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"
#include "skinning/io/skeleton_io.h"

namespace fs = std::filesystem;

namespace skinning::cli {
namespace {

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
    lost = std::max(
        {lost, (heads - exactHeads).rowwise().norm().maxCoeff(), (tails - exactTails).rowwise().norm().maxCoeff()});
  }
  io::writeDmat(dir / "pose.dmat", Q);
  io::writeDmat(dir / "rootpos.dmat", rootpos);
  std::cout << "wrote pose.dmat and rootpos.dmat: " << L << " reference frames over " << formatNumber(duration)
            << " s (" << formatNumber(rate) << " per second; play them with --duration " << formatNumber(duration)
            << ")\n";
  if (!dropped.empty() && lost > tolerance) {
    std::string what;
    for (const auto& d : dropped) what += (what.empty() ? "" : ", ") + d;
    std::cout << "cannot represent in the course format: " << what
              << "; left out (largest joint displacement lost: " << formatNumber(lost) << ", "
              << formatNumber(100.0 * lost / boundingBoxDiagonal(c.mesh.V)) << "% of the mesh diagonal)\n";
  }
  return 0;
}

}  // namespace

Command convertCommand() {
  return {"convert",
          "skinning convert MODEL|DIR [--animation N|NAME|all] --out-dir DIR [--rate R] [--subdivide N]",
          "write an imported character in the course folder layout (rest.obj, rest.skel, pose.dmat, ...); says what "
          "the layout cannot hold",
          {"animation", "out-dir", "rate", "subdivide"},
          {},
          cmdConvert};
}

}  // namespace skinning::cli
