// Writes the project's default character into a folder, in the dataset formats:
//   rest.obj, rest.skel, handles.dmat, pose.dmat, rootpos.dmat, eg0..eg3.obj/.dmat
// A segmented tube ("caterpillar") around a 4-bone chain, bulging between the
// joints, with a 9-frame waving animation that also moves the root, and four
// example shapes for context-aware deformation: each bends one joint (the last
// one all three) with a smooth joint and a "muscle" that swells on the bone
// before the bent joint, the kind of detail skinning alone cannot produce.
//
// usage: make_default_character OUT_DIR
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include "skinning/animation.h"
#include "skinning/error.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"
#include "skinning/io/skeleton_io.h"
#include "skinning/synthetic.h"

namespace {

// An example shape: the tube bent by `bend` (radians about +z per joint, joint k
// between bone k-1 and bone k), with smooth joints and swelling muscles.
//
// A vertex at rest abscissa x near joint k follows bone k-1 rotated about the
// joint by s * bend[k], s rising smoothly from 0 to 1 across the joint, so the
// joint bends along an arc instead of folding. Before that, the radius of the
// middle of bone k-1 grows with |bend[k]|.
Eigen::MatrixXd exampleShape(const skinning::Character& c, const std::vector<double>& bend, double boneLength,
                             double jointWidth) {
  const int K = c.skeleton.boneCount();
  skinning::PoseParameters parameters = skinning::PoseParameters::rest(K);
  for (int k = 1; k < K; ++k) parameters.local[k] = Eigen::AngleAxisd(bend[k], Eigen::Vector3d::UnitZ());
  const skinning::SkeletonPose pose = skinning::forwardKinematics(c.skeleton, parameters);

  Eigen::MatrixXd V = c.mesh.V;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    Eigen::Vector3d p = c.mesh.V.row(i).transpose();
    const double x = p.x();
    // Muscles: radial swelling of the middle of each bone before a bent joint.
    const int own = std::min(K - 1, static_cast<int>(x / boneLength));
    if (own + 1 < K) {
      const double u = (x - own * boneLength) / boneLength;  // 0..1 along the bone
      const double bump = std::pow(std::sin(M_PI * u), 4);
      const double swell = 1.0 + 0.3 * std::abs(bend[own + 1]) / (0.5 * M_PI) * bump;
      p.y() *= swell;
      p.z() *= swell;
    }
    // Joints: the nearest joint decides between the bone before and after it.
    const int joint = std::clamp(static_cast<int>(std::lround(x / boneLength)), 1, K - 1);
    const double d = (x - joint * boneLength) / jointWidth;
    const double s = d <= -1 ? 0.0 : d >= 1 ? 1.0 : 0.5 + 0.75 * d - 0.25 * d * d * d;  // smoothstep on [-1, 1]
    if (std::abs(x - joint * boneLength) > jointWidth) {
      V.row(i) = pose.bones[own].apply(p).transpose();
      continue;
    }
    const Eigen::Vector3d head = c.skeleton.heads().row(joint).transpose();
    const skinning::RigidTransform partial{
        Eigen::Quaterniond(Eigen::AngleAxisd(s * bend[joint], Eigen::Vector3d::UnitZ())), Eigen::Vector3d::Zero()};
    const Eigen::Vector3d aroundJoint = partial.apply(p - head) + head;
    V.row(i) = pose.bones[joint - 1].apply(aroundJoint).transpose();
  }
  return V;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_default_character OUT_DIR\n";
    return 2;
  }
  try {
    namespace fs = std::filesystem;
    const fs::path out = argv[1];
    fs::create_directories(out);

    skinning::TubeOptions options;
    options.bones = 4;
    options.ringsPerBone = 16;
    options.sides = 32;
    options.length = 4.0;
    options.radius = 0.32;
    options.bulge = 0.35;
    options.handleFraction = 0.25;
    options.frames = 9;
    options.maxBendDegrees = 55.0;
    const skinning::SyntheticCharacter tube = skinning::makeTube(options);
    const skinning::Character& c = tube.character;
    const int K = c.skeleton.boneCount();
    const int L = c.animation->frameCount();

    skinning::io::writeObj(out / "rest.obj", c.mesh.V, c.mesh.F);
    skinning::io::writeSkel(out / "rest.skel", c.skeleton);
    skinning::io::writeDmat(out / "handles.dmat", Eigen::MatrixXi(tube.handles));

    Eigen::MatrixXd pose(K * L, 4);
    for (int l = 0; l < L; ++l)
      for (int k = 0; k < K; ++k) pose.row(l * K + k) = skinning::quaternionToXYZW(c.animation->rotation(l, k));
    skinning::io::writeDmat(out / "pose.dmat", pose);

    // The root head bobs up and forward, so root motion is part of the demo.
    Eigen::MatrixXd rootpos(L, 3);
    const Eigen::RowVector3d head = c.skeleton.heads().row(c.skeleton.primaryRoot());
    for (int l = 0; l < L; ++l) {
      const double phase = static_cast<double>(l) / (L - 1);
      rootpos.row(l) = head + Eigen::RowVector3d(0.4 * phase, 0.25 * std::sin(2 * M_PI * phase), 0.0);
    }
    skinning::io::writeDmat(out / "rootpos.dmat", rootpos);

    const double boneLength = options.length / options.bones;
    const std::vector<std::vector<double>> bends = {
        {0, 1.2, 0, 0}, {0, 0, 1.2, 0}, {0, 0, 0, 1.2}, {0, -0.6, -0.6, -0.6}};
    for (std::size_t j = 0; j < bends.size(); ++j) {
      const std::string name = "eg" + std::to_string(j);
      skinning::io::writeObj(out / (name + ".obj"), exampleShape(c, bends[j], boneLength, 0.3 * boneLength), c.mesh.F);
      Eigen::MatrixXd examplePose(K, 4);
      for (int k = 0; k < K; ++k)
        examplePose.row(k) =
            skinning::quaternionToXYZW(Eigen::Quaterniond(Eigen::AngleAxisd(bends[j][k], Eigen::Vector3d::UnitZ())));
      skinning::io::writeDmat(out / (name + ".dmat"), examplePose);
    }
    std::cout << "wrote " << c.mesh.vertexCount() << " vertices, " << c.mesh.faceCount() << " faces, " << K
              << " bones, " << L << " reference frames, " << bends.size() << " examples to " << out.string() << '\n';
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "make_default_character: " << e.what() << '\n';
    return 1;
  }
}
