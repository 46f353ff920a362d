// Writes the project's default character into a folder, in the dataset formats:
//   rest.obj, rest.skel, handles.dmat, pose.dmat, rootpos.dmat
// A segmented tube ("caterpillar") around a 4-bone chain, bulging between the
// joints, with a 9-frame waving animation that also moves the root.
//
// usage: make_default_character OUT_DIR
#include <cmath>
#include <filesystem>
#include <iostream>

#include "skinning/error.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"
#include "skinning/io/skeleton_io.h"
#include "skinning/synthetic.h"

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
    std::cout << "wrote " << c.mesh.vertexCount() << " vertices, " << c.mesh.faceCount() << " faces, " << K
              << " bones, " << L << " reference frames to " << out.string() << '\n';
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "make_default_character: " << e.what() << '\n';
    return 1;
  }
}
