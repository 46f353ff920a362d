// Dataset folders (Character::load), handle files, mesh utilities and the
// synthetic tube character.
#include <gtest/gtest.h>

#include <cmath>

#include "core_test_util.h"
#include "skinning/character.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"
#include "skinning/io/skeleton_io.h"
#include "skinning/synthetic.h"

using namespace skinning;
using skinning::test::ScratchFolder;
using skinning::test::throwsFileError;

namespace {

// Writes the tube as a dataset folder: rest.obj, rest.skel, pose.dmat,
// rootpos.dmat, handles.dmat and one example eg0.obj/eg0.dmat.
void writeTubeFolder(const SyntheticCharacter& tube, const std::filesystem::path& dir) {
  const Character& c = tube.character;
  io::writeObj(dir / "rest.obj", c.mesh.V, c.mesh.F);
  io::writeSkel(dir / "rest.skel", c.skeleton);
  const Animation& a = *c.animation;
  Eigen::MatrixXd Q(a.frameCount() * a.boneCount(), 4);
  for (int l = 0; l < a.frameCount(); ++l)
    for (int b = 0; b < a.boneCount(); ++b) Q.row(l * a.boneCount() + b) = quaternionToXYZW(a.rotation(l, b));
  io::writeDmat(dir / "pose.dmat", Q);
  Eigen::MatrixXd rootpos = Eigen::MatrixXd::Zero(a.frameCount(), 3);
  rootpos.col(1).setLinSpaced(a.frameCount(), 0.0, 1.0);
  io::writeDmat(dir / "rootpos.dmat", rootpos);
  io::writeDmat(dir / "handles.dmat", Eigen::MatrixXi(tube.handles));
  Eigen::MatrixXd V = c.mesh.V;
  V.col(1).array() += 0.5;
  io::writeObj(dir / "eg0.obj", V, c.mesh.F);
  io::writeDmat(dir / "eg0.dmat", Eigen::MatrixXd(Q.topRows(a.boneCount())));
}

}  // namespace

TEST(Character, LoadsADatasetFolder) {
  ScratchFolder dir;
  const SyntheticCharacter tube = makeTube();
  writeTubeFolder(tube, dir.path());
  const Character c = Character::load(dir.path());
  EXPECT_EQ(c.directory, dir.path());
  EXPECT_EQ(c.mesh.V, tube.character.mesh.V);
  EXPECT_EQ(c.mesh.F, tube.character.mesh.F);
  EXPECT_EQ(c.skeleton.parents(), tube.character.skeleton.parents());
  ASSERT_TRUE(c.animation.has_value());
  EXPECT_EQ(c.animation->frameCount(), tube.character.animation->frameCount());
  // rootpos row l minus the rest head of bone 0 (the origin): (0, l / (L - 1), 0).
  EXPECT_TRUE(c.animation->frame(c.animation->frameCount() - 1).worldTranslation.isApprox(Eigen::Vector3d(0, 1, 0)));
  ASSERT_EQ(c.examples.size(), 1u);
  EXPECT_EQ(c.examples[0].name, "eg0");
  EXPECT_DOUBLE_EQ(c.examples[0].V(0, 1), tube.character.mesh.V(0, 1) + 0.5);
  EXPECT_EQ(c.examples[0].pose.local.size(), 4u);
  EXPECT_EQ(c.handlesPath(), dir.path() / "handles.dmat");
  EXPECT_EQ(loadHandles(c.handlesPath(), c.mesh.vertexCount(), c.skeleton.boneCount()), tube.handles);
}

TEST(Character, OptionalFilesMayBeAbsentAndTgfIsAccepted) {
  ScratchFolder dir;
  const SyntheticCharacter tube = makeTube();
  io::writeObj(dir.path() / "rest.obj", tube.character.mesh.V, tube.character.mesh.F);
  dir.write("rest.tgf", "1 0 0 0\n2 1 0 0\n3 2 0 0\n#\n1 2\n2 3\n");
  const Character c = Character::load(dir.path());
  EXPECT_FALSE(c.animation.has_value());
  EXPECT_TRUE(c.examples.empty());
  EXPECT_EQ(c.skeleton.boneCount(), 2);
  EXPECT_EQ(c.skeleton.parent(1), 0);
}

TEST(Character, MissingOrInconsistentFilesAreErrors) {
  ScratchFolder dir;
  const SyntheticCharacter tube = makeTube();
  EXPECT_TRUE(throwsFileError([&] { Character::load(dir.path() / "nothing"); }, "nothing", 0, "not a dataset folder"));
  EXPECT_TRUE(throwsFileError([&] { Character::load(dir.path()); }, "rest.obj", 0, "cannot open file"));
  io::writeObj(dir.path() / "rest.obj", tube.character.mesh.V, tube.character.mesh.F);
  EXPECT_TRUE(throwsFileError([&] { Character::load(dir.path()); }, "rest.skel", 0, "no rest.skel or rest.tgf"));
  writeTubeFolder(tube, dir.path());
  // Example with a different vertex count.
  io::writeObj(dir.path() / "eg0.obj", tube.character.mesh.V.topRows(10), Eigen::MatrixXi(0, 3));
  EXPECT_TRUE(throwsFileError([&] { Character::load(dir.path()); }, "eg0.obj", 0,
                              "expected a " + std::to_string(tube.character.mesh.vertexCount()) + " x 3 matrix"));
  // Example without its pose.
  writeTubeFolder(tube, dir.path());
  std::filesystem::remove(dir.path() / "eg0.dmat");
  EXPECT_TRUE(throwsFileError([&] { Character::load(dir.path()); }, "eg0.dmat", 0, "example pose missing"));
  // An animation for a different skeleton.
  writeTubeFolder(tube, dir.path());
  dir.write("pose.dmat", "4 3\n0 0 0\n0 0 0\n0 0 0\n1 1 1\n");
  EXPECT_TRUE(throwsFileError([&] { Character::load(dir.path()); }, "pose.dmat", 0,
                              "3 rotations is not a positive multiple of the skeleton's 4 bones"));
}

TEST(Character, DirectoryInPlaceOfAFileIsAnError) {
  const SyntheticCharacter tube = makeTube(TubeOptions{.bones = 2, .ringsPerBone = 2, .sides = 4, .frames = 2});
  // Each file of the folder replaced by a directory of its name, alone.
  for (const std::string name :
       {"rest.obj", "rest.skel", "pose.dmat", "rootpos.dmat", "eg0.obj", "eg0.dmat", "handles.dmat"}) {
    SCOPED_TRACE(name);
    ScratchFolder dir;
    writeTubeFolder(tube, dir.path());
    std::filesystem::remove(dir.path() / name);
    std::filesystem::create_directory(dir.path() / name);
    if (name == "handles.dmat") {
      const Character c = Character::load(dir.path());
      EXPECT_TRUE(throwsFileError([&] { loadHandles(c.handlesPath(), c.mesh.vertexCount(), c.skeleton.boneCount()); },
                                  name, 0, "is a directory, expected a file"));
    } else {
      EXPECT_TRUE(throwsFileError([&] { Character::load(dir.path()); }, name, 0, "is a directory, expected a file"));
    }
  }
  // A directory rest.skel is not skipped in favour of rest.tgf; a directory rest.tgf is reported too.
  ScratchFolder dir;
  writeTubeFolder(tube, dir.path());
  dir.write("rest.tgf", "1 0 0 0\n2 1 0 0\n3 2 0 0\n#\n1 2\n2 3\n");
  std::filesystem::remove(dir.path() / "rest.skel");
  std::filesystem::create_directory(dir.path() / "rest.skel");
  EXPECT_TRUE(throwsFileError([&] { Character::load(dir.path()); }, "rest.skel", 0, "is a directory"));
  std::filesystem::remove(dir.path() / "rest.skel");
  std::filesystem::remove(dir.path() / "rest.tgf");
  std::filesystem::create_directory(dir.path() / "rest.tgf");
  EXPECT_TRUE(throwsFileError([&] { Character::load(dir.path()); }, "rest.tgf", 0, "is a directory"));
  // An example directory without a pose is reported as a directory, not as a missing pose.
  std::filesystem::remove(dir.path() / "rest.tgf");
  writeTubeFolder(tube, dir.path());
  std::filesystem::create_directory(dir.path() / "eg1.obj");
  EXPECT_TRUE(throwsFileError([&] { Character::load(dir.path()); }, "eg1.obj", 0, "is a directory"));
}

TEST(Character, FilesInAnyLineEndingLoadLikeLf) {
  // The whole folder converted to CRLF, to CR only and given byte-order marks.
  const SyntheticCharacter tube = makeTube(TubeOptions{.bones = 3, .ringsPerBone = 2, .sides = 4, .frames = 3});
  ScratchFolder reference;
  writeTubeFolder(tube, reference.path());
  const Character expected = Character::load(reference.path());
  for (const std::string ending : {"\r\n", "\r"}) {
    SCOPED_TRACE(::testing::PrintToString(ending));
    ScratchFolder dir;
    for (const auto& entry : std::filesystem::directory_iterator(reference.path())) {
      std::string text;
      for (char ch : skinning::test::readFile(entry.path())) text += ch == '\n' ? ending : std::string(1, ch);
      dir.write(entry.path().filename().string(), "\xEF\xBB\xBF" + text);
    }
    const Character c = Character::load(dir.path());
    EXPECT_EQ(c.mesh.V, expected.mesh.V);
    EXPECT_EQ(c.mesh.F, expected.mesh.F);
    EXPECT_EQ(c.skeleton.heads(), expected.skeleton.heads());
    EXPECT_EQ(c.skeleton.parents(), expected.skeleton.parents());
    ASSERT_TRUE(c.animation.has_value());
    EXPECT_EQ(c.animation->frameCount(), expected.animation->frameCount());
    EXPECT_EQ(c.animation->frame(2).worldTranslation, expected.animation->frame(2).worldTranslation);
    ASSERT_EQ(c.examples.size(), 1u);
    EXPECT_EQ(c.examples[0].V, expected.examples[0].V);
    EXPECT_EQ(loadHandles(c.handlesPath(), c.mesh.vertexCount(), c.skeleton.boneCount()), tube.handles);
  }
}

TEST(Handles, WrongSizeOrBoneOutOfRangeIsAnError) {
  ScratchFolder dir;
  const auto ok = dir.write("h.dmat", "1 4\n-1\n0\n2\n1\n");
  EXPECT_EQ(loadHandles(ok, 4, 3), Eigen::Vector4i(-1, 0, 2, 1));
  EXPECT_TRUE(throwsFileError([&] { loadHandles(ok, 5, 3); }, "h.dmat", 0,
                              "expected a 5 x 1 matrix (rows x columns), found 4 x 1"));
  EXPECT_TRUE(throwsFileError([&] { loadHandles(ok, 4, 2); }, "h.dmat", 0, "vertex 2 names bone 2, outside -1..1"));
  const auto neg = dir.write("n.dmat", "1 2\n-2\n0\n");
  EXPECT_TRUE(throwsFileError([&] { loadHandles(neg, 2, 3); }, "n.dmat", 0, "vertex 0 names bone -2"));
  EXPECT_TRUE(throwsFileError([&] { loadHandles(dir.path() / "none.dmat", 2, 3); }, "none.dmat", 0, "cannot open"));
}

TEST(Handles, CountsPerBone) {
  const Eigen::VectorXi H = (Eigen::VectorXi(6) << -1, 0, 2, 2, -1, 2).finished();
  EXPECT_EQ(handleCounts(H, 4), (std::vector<int>{1, 0, 3, 0}));
}

TEST(Mesh, FaceWeightsAreVertexMeans) {
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 1, 3, 2;
  Eigen::MatrixXd W(4, 2);
  W << 1, 0, 0.5, 0.5, 0, 1, 0.25, 0.75;
  const Eigen::MatrixXd H = faceWeights(F, W);
  ASSERT_EQ(H.rows(), 2);
  EXPECT_TRUE(H.row(0).isApprox(Eigen::RowVector2d(0.5, 0.5)));
  EXPECT_TRUE(H.row(1).isApprox(Eigen::RowVector2d(0.25, 0.75)));
}

TEST(Mesh, ConnectedComponentsAreasAndBoundingBox) {
  Mesh m;
  m.V.resize(7, 3);
  m.V << 0, 0, 0, 2, 0, 0, 0, 3, 0,  // triangle of area 3
      5, 5, 5, 6, 5, 5, 5, 6, 5,     // a second, separate triangle
      -1, 9, 2;                      // a vertex in no face
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 3, 4, 5;
  const Components c = connectedComponents(m);
  EXPECT_EQ(c.count, 3);
  EXPECT_EQ(c.label(0), c.label(2));
  EXPECT_NE(c.label(0), c.label(3));
  EXPECT_NE(c.label(6), c.label(3));
  EXPECT_EQ(c.label.maxCoeff(), 2);
  const Eigen::VectorXd A = doubleAreas(m);
  EXPECT_DOUBLE_EQ(A(0), 6.0);
  EXPECT_DOUBLE_EQ(A(1), 1.0);
  EXPECT_DOUBLE_EQ(boundingBoxDiagonal(m.V), std::sqrt(49.0 + 81.0 + 25.0));
  EXPECT_EQ(boundingBoxDiagonal(Eigen::MatrixXd(0, 3)), 0.0);
}

TEST(SyntheticTube, IsAClosedRiggedCharacter) {
  const TubeOptions o;
  const SyntheticCharacter tube = makeTube(o);
  const Mesh& m = tube.character.mesh;
  const int rings = o.bones * o.ringsPerBone + 1;
  EXPECT_EQ(m.vertexCount(), rings * o.sides + 2);
  EXPECT_EQ(m.faceCount(), 2 * (rings - 1) * o.sides + 2 * o.sides);
  // Closed genus-0 surface: V - E + F = 2 with E = 3F/2.
  EXPECT_EQ(m.vertexCount() - 3 * m.faceCount() / 2 + m.faceCount(), 2);
  EXPECT_EQ(connectedComponents(m).count, 1);
  EXPECT_GT(doubleAreas(m).minCoeff(), 0.0);
  // Outward orientation: the signed volume is positive (about pi r^2 L).
  double volume = 0;
  for (Eigen::Index f = 0; f < m.faceCount(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    volume += a.dot(b.cross(c)) / 6.0;
  }
  EXPECT_NEAR(volume, M_PI * o.radius * o.radius * o.length, 0.02 * volume);

  const Skeleton& s = tube.character.skeleton;
  EXPECT_EQ(s.boneCount(), o.bones);
  EXPECT_EQ(s.roots(), std::vector<int>{0});
  for (int k = 1; k < o.bones; ++k) EXPECT_EQ(s.parent(k), k - 1);
  // Every bone has handle vertices, all near the bone's middle.
  const auto counts = handleCounts(tube.handles, o.bones);
  for (int k = 0; k < o.bones; ++k) EXPECT_GT(counts[k], 0) << k;
  const double boneLength = o.length / o.bones;
  for (Eigen::Index v = 0; v < m.vertexCount(); ++v)
    if (tube.handles(v) >= 0) {
      EXPECT_LE(std::abs(m.V(v, 0) - (tube.handles(v) + 0.5) * boneLength),
                0.5 * o.handleFraction * boneLength + 1e-12);
    }
  ASSERT_TRUE(tube.character.animation.has_value());
  EXPECT_EQ(tube.character.animation->frameCount(), o.frames);
}

TEST(SyntheticTube, InvalidOptionsAreErrors) {
  EXPECT_THROW(makeTube(TubeOptions{.bones = 0}), Error);
  EXPECT_THROW(makeTube(TubeOptions{.sides = 2}), Error);
  EXPECT_THROW(makeTube(TubeOptions{.radius = -1}), Error);
}
