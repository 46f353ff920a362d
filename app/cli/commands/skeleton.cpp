// skinning skeleton: see the usage below.
#include <iostream>

#include "../common.h"
#include "skinning/frame_export.h"
#include "skinning/io/obj.h"
#include "skinning/io/output_file.h"

namespace fs = std::filesystem;

namespace skinning::cli {
namespace {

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
    const std::vector<double> times = evenTimes(frames, duration);
    reportStaleFrames(
        writeFrameFolder(*dir, "skeleton_", frames,
                         [&](long long i, std::ostream& out) { write(times[static_cast<std::size_t>(i)], out); }),
        "skeleton_", *dir);
    std::cout << "wrote " << frames << " skeleton frames over " << formatTime(duration) << " s to " << *dir << '\n';
  } else {
    const double t = timeArgument(args, *c.animation, duration);
    const std::string out = args.required("out");
    io::writeFileAtomically(out, [&](std::ostream& stream) { write(t, stream); });
    std::cout << "wrote skeleton at t = " << t << " s of " << duration << " s (" << c.skeleton.boneCount()
              << " bones) to " << out << '\n';
  }
  return 0;
}

}  // namespace

Command skeletonCommand() {
  return {"skeleton",
          "skinning skeleton DIR|MODEL [--animation N|NAME|all] [--duration D | --rate R] [--loop] [--mesh] (--time T "
          "--out joints.obj | --frames N "
          "--out-dir DIR)",
          "posed skeleton (joints as OBJ vertices, bones as 'l' lines; --mesh: cylinders and spheres)",
          {"duration", "rate", "time", "out", "frames", "out-dir", "animation"},
          {"loop", "mesh"},
          cmdSkeleton};
}

}  // namespace skinning::cli
