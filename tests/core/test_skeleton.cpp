// Skeleton validation and the .skel / .tgf readers.
#include <gtest/gtest.h>

#include "core_test_util.h"
#include "skinning/error.h"
#include "skinning/io/skeleton_io.h"
#include "skinning/skeleton.h"
#include "skinning/synthetic.h"

using namespace skinning;
using skinning::test::ScratchFolder;
using skinning::test::throwsError;
using skinning::test::throwsFileError;

namespace {

// K bones along +x (bone k from x = k to x = k + 1).
Skeleton chain(int K, const Eigen::MatrixXi& edges) {
  Eigen::MatrixXd heads(K, 3), tails(K, 3);
  for (int k = 0; k < K; ++k) {
    heads.row(k) << k, 0, 0;
    tails.row(k) << k + 1, 0, 0;
  }
  return Skeleton(heads, tails, edges);
}

// `text` (LF line endings) with each "\n" replaced by `ending`.
std::string withLineEnding(const std::string& text, const std::string& ending) {
  std::string out;
  for (char c : text) out += c == '\n' ? ending : std::string(1, c);
  return out;
}

Eigen::MatrixXi edgeList(std::initializer_list<std::pair<int, int>> pairs) {
  Eigen::MatrixXi E(static_cast<Eigen::Index>(pairs.size()), 2);
  int i = 0;
  for (auto [p, c] : pairs) E.row(i++) << p, c;
  return E;
}

}  // namespace

TEST(Skeleton, ParentsRootsAndTopologicalOrder) {
  // Edges listed child-first and with parents of higher index than children.
  const Skeleton s = chain(5, edgeList({{4, 3}, {3, 0}, {4, 1}, {2, 4}}));
  EXPECT_EQ(s.boneCount(), 5);
  EXPECT_EQ(s.parents(), (Eigen::VectorXi(5) << 3, 4, -1, 4, 2).finished());
  EXPECT_EQ(s.roots(), std::vector<int>{2});
  EXPECT_EQ(s.primaryRoot(), 2);
  const auto& order = s.topologicalOrder();
  ASSERT_EQ(order.size(), 5u);
  std::vector<int> position(5);
  for (int i = 0; i < 5; ++i) position[order[i]] = i;
  for (int b = 0; b < 5; ++b)
    if (s.parent(b) >= 0) {
      EXPECT_LT(position[s.parent(b)], position[b]) << "bone " << b << " before its parent";
    }
}

TEST(Skeleton, MultipleRootsAreAllowedAndThePrimaryIsTheLowestIndex) {
  const Skeleton s = chain(6, edgeList({{5, 4}, {1, 2}}));
  EXPECT_EQ(s.roots(), (std::vector<int>{0, 1, 3, 5}));
  EXPECT_EQ(s.primaryRoot(), 0);
  const Skeleton noEdges = chain(3, Eigen::MatrixXi(0, 2));
  EXPECT_EQ(noEdges.roots().size(), 3u);
}

TEST(Skeleton, EdgesRoundTrip) {
  const Skeleton s = chain(4, edgeList({{0, 1}, {1, 2}, {0, 3}}));
  const Eigen::MatrixXi E = s.edges();
  ASSERT_EQ(E.rows(), 3);
  const Skeleton t(s.heads(), s.tails(), E);
  EXPECT_EQ(t.parents(), s.parents());
}

TEST(Skeleton, CycleIsAnErrorNamingItsBones) {
  EXPECT_TRUE(throwsError([] { chain(4, edgeList({{0, 1}, {2, 3}, {3, 2}})); }, "cycle through bones 2, 3"));
  EXPECT_TRUE(throwsError([] { chain(3, edgeList({{0, 1}, {1, 2}, {2, 0}})); }, "cycle through bones 0, 1, 2"));
  // Bones hanging off a cycle are not on it.
  EXPECT_TRUE(throwsError([] { chain(5, edgeList({{1, 2}, {2, 1}, {2, 3}, {3, 4}})); }, "cycle through bones 1, 2"));
}

TEST(Skeleton, BoneWithTwoParentsIsAnError) {
  EXPECT_TRUE(throwsError([] { chain(3, edgeList({{0, 2}, {1, 2}})); }, "bone 2 has two parents (0 and 1)"));
}

TEST(Skeleton, OwnParentIsAnError) {
  EXPECT_TRUE(throwsError([] { chain(3, edgeList({{1, 1}})); }, "bone 1 is its own parent"));
}

TEST(Skeleton, EdgeNamingAMissingBoneIsAnError) {
  EXPECT_TRUE(throwsError([] { chain(3, edgeList({{0, 3}})); }, "edge (0, 3) names a bone outside 0..2"));
  EXPECT_TRUE(throwsError([] { chain(3, edgeList({{-1, 2}})); }, "names a bone outside"));
}

TEST(Skeleton, ZeroLengthBoneIsAnError) {
  Eigen::MatrixXd heads(2, 3), tails(2, 3);
  heads << 0, 0, 0, 1, 1, 1;
  tails << 1, 0, 0, 1, 1, 1;
  EXPECT_TRUE(
      throwsError([&] { Skeleton(heads, tails, Eigen::MatrixXi(0, 2)); }, "bone 1 has zero length (head equals tail)"));
}

TEST(Skeleton, MalformedMatricesAreErrors) {
  EXPECT_TRUE(
      throwsError([] { Skeleton(Eigen::MatrixXd(0, 3), Eigen::MatrixXd(0, 3), Eigen::MatrixXi()); }, "no bones"));
  EXPECT_TRUE(throwsError([] { Skeleton(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Ones(3, 3), Eigen::MatrixXi()); },
                          "K x 3"));
  Eigen::MatrixXd heads = Eigen::MatrixXd::Zero(1, 3), tails = Eigen::MatrixXd::Ones(1, 3);
  heads(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(throwsError([&] { Skeleton(heads, tails, Eigen::MatrixXi()); }, "non-finite"));
  EXPECT_TRUE(throwsError([] { chain(2, Eigen::MatrixXi::Zero(1, 3)); }, "P x 2"));
}

TEST(Skeleton, EdgeLocationsPrefixTheMessages) {
  Eigen::MatrixXd heads(2, 3), tails(2, 3);
  heads << 0, 0, 0, 1, 0, 0;
  tails << 1, 0, 0, 2, 0, 0;
  EXPECT_TRUE(throwsError(
      [&] {
        Skeleton(heads, tails, edgeList({{0, 1}, {1, 7}}), {"a.skel:3", "a.skel:4"});
      },
      "a.skel:4: edge (1, 7)"));
}

// ---- .skel ---------------------------------------------------------------------

TEST(SkelFile, ReadsBonesHierarchyCommentsAndBlankLines) {
  ScratchFolder dir;
  const auto p = dir.write("rest.skel",
                           "# Skeleton Structure\n"
                           "b 0 0 0 0 1 0\n"
                           "\n"
                           "b 0 1 0 0 2 0.5\r\n"
                           "b 0 0 0 1e-1 -1 0\n"
                           "# Bones parent indices\n"
                           "p 0 1\n");
  const Skeleton s = io::readSkel(p);
  ASSERT_EQ(s.boneCount(), 3);
  EXPECT_EQ(s.heads().row(1), Eigen::RowVector3d(0, 1, 0));
  EXPECT_EQ(s.tails().row(1), Eigen::RowVector3d(0, 2, 0.5));
  EXPECT_EQ(s.tails().row(2), Eigen::RowVector3d(0.1, -1, 0));
  EXPECT_EQ(s.parents(), Eigen::Vector3i(-1, 0, -1));
  EXPECT_EQ(s.roots(), (std::vector<int>{0, 2}));
}

TEST(SkelFile, WriteReadRoundTripIsExact) {
  ScratchFolder dir;
  const Skeleton s = makeTube(TubeOptions{.bones = 5, .length = 3.3}).character.skeleton;
  io::writeSkel(dir.path() / "t.skel", s);
  const Skeleton r = io::readSkeleton(dir.path() / "t.skel");
  EXPECT_EQ(r.heads(), s.heads());
  EXPECT_EQ(r.tails(), s.tails());
  EXPECT_EQ(r.parents(), s.parents());
}

TEST(SkelFile, MalformedLinesNameFileLineAndProblem) {
  ScratchFolder dir;
  EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.write("a.skel", "b 0 0 0 1 1\n")); }, "a.skel", 1,
                              "bone line must be 'b hx hy hz tx ty tz', found 5 numbers"));
  EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.write("b.skel", "b 0 0 0 1 1 1\nb 0 0 0 1 one 1\n")); }, "b.skel",
                              2, "not a number: 'one'"));
  EXPECT_TRUE(
      throwsFileError([&] { io::readSkel(dir.write("c.skel", "b 0 0 0 1 1 nan\n")); }, "c.skel", 1, "NaN or infinite"));
  EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.write("d.skel", "b 0 0 0 1 1 1\nbone 1\n")); }, "d.skel", 2,
                              "unknown statement 'bone'"));
  EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.write("e.skel", "b 0 0 0 1 1 1\np 0\n")); }, "e.skel", 2,
                              "hierarchy line must be 'p PARENT CHILD'"));
  EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.write("f.skel", "b 0 0 0 1 1 1\np 0 -1\n")); }, "f.skel", 2,
                              "index -1 out of range"));
  EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.write("g.skel", "b 0 0 0 1 1 1\np 0 x\n")); }, "g.skel", 2,
                              "not an integer: 'x'"));
  EXPECT_TRUE(
      throwsFileError([&] { io::readSkel(dir.write("h.skel", "# nothing\n")); }, "h.skel", 0, "no bones defined"));
  EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.path() / "absent.skel"); }, "absent.skel", 0, "cannot open"));
}

TEST(SkelFile, ByteOrderMarkAndEveryLineEndingReadLikeLf) {
  ScratchFolder dir;
  const Skeleton s = makeTube(TubeOptions{.bones = 4}).character.skeleton;
  io::writeSkel(dir.path() / "lf.skel", s);
  // Starts with a comment, so also check a mark in front of a `b` line.
  const std::string written = skinning::test::readFile(dir.path() / "lf.skel");
  const std::string lf = written.substr(written.find('\n') + 1);
  ASSERT_EQ(lf.rfind("b ", 0), 0u);
  for (const std::string& text : {written, lf}) {
    const std::vector<std::pair<std::string, std::string>> variants = {
        {"lf.skel", text},
        {"bom.skel", "\xEF\xBB\xBF" + text},
        {"crlf.skel", withLineEnding(text, "\r\n")},
        {"cr.skel", withLineEnding(text, "\r")},
        {"bom-crlf.skel", "\xEF\xBB\xBF" + withLineEnding(text, "\r\n")},
    };
    for (const auto& [name, content] : variants) {
      SCOPED_TRACE(name);
      const Skeleton r = io::readSkel(dir.write(name, content));
      EXPECT_EQ(r.heads(), s.heads());
      EXPECT_EQ(r.tails(), s.tails());
      EXPECT_EQ(r.parents(), s.parents());
    }
  }
}

TEST(SkelFile, ErrorLinesAreCountedInEveryLineEnding) {
  ScratchFolder dir;
  const std::string lf = "b 0 0 0 1 0 0\n# c\nb 1 0 0 2 y 0\n";
  const std::string hierarchy = "b 0 0 0 1 0 0\nb 1 0 0 2 0 0\n\np 0 1\np 1 0\n";
  for (const std::string ending : {"\n", "\r\n", "\r"}) {
    SCOPED_TRACE(::testing::PrintToString(ending));
    EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.write("e.skel", withLineEnding(lf, ending))); }, "e.skel", 3,
                                "not a number: 'y'"));
    // Errors found after reading (the hierarchy) name the edge's line too.
    EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.write("h.skel", withLineEnding(hierarchy, ending))); }, "h.skel",
                                5, "cycle through bones 0, 1"));
  }
  // Mixed: CR, CRLF, LF.
  EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.write("m.skel", "b 0 0 0 1 0 0\r# c\r\nb 1 0 0 2 y 0\n")); },
                              "m.skel", 3, "not a number: 'y'"));
}

TEST(SkelFile, DirectoryInPlaceOfTheFileIsAnError) {
  ScratchFolder dir;
  std::filesystem::create_directory(dir.path() / "rest.skel");
  EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.path() / "rest.skel"); }, "rest.skel", 0,
                              "is a directory, expected a file"));
  std::filesystem::create_directory(dir.path() / "rest.tgf");
  EXPECT_TRUE(
      throwsFileError([&] { io::readTgf(dir.path() / "rest.tgf"); }, "rest.tgf", 0, "is a directory, expected a file"));
}

TEST(SkelFile, InvalidHierarchyNamesTheEdgeLine) {
  ScratchFolder dir;
  const std::string bones = "b 0 0 0 1 0 0\nb 1 0 0 2 0 0\nb 2 0 0 3 0 0\n";
  EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.write("a.skel", bones + "p 0 1\np 1 5\n")); }, "a.skel", 5,
                              "edge (1, 5) names a bone outside 0..2"));
  EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.write("b.skel", bones + "p 0 2\n# x\np 1 2\n")); }, "b.skel", 6,
                              "bone 2 has two parents (0 and 1)"));
  EXPECT_TRUE(
      throwsFileError([&] { io::readSkel(dir.write("c.skel", bones + "p 1 2\np 2 1\n")); }, "c.skel", 5,
                      "cycle through bones 1, 2"));  // the line of the edge giving the lowest cycle bone its parent
  EXPECT_TRUE(throwsFileError([&] { io::readSkel(dir.write("d.skel", bones + "b 4 4 4 4 4 4\n")); }, "d.skel", 4,
                              "bone 3 has zero length"));
}

// ---- .tgf ----------------------------------------------------------------------

TEST(TgfFile, ReadsJointsBonesAndDerivesParentsFromSharedJoints) {
  ScratchFolder dir;
  // Joints 1..4 (1-based as libigl writes them); bone lines with extra flags;
  // a third section (point handles) that carries nothing for us.
  const auto p = dir.write("rest.tgf",
                           "1 0 0 0\n"
                           "2 0 1 0\n"
                           "3 0 2 0\n"
                           "4 1 1 0\n"
                           "#\n"
                           "2 3 1 0 0 0\n"
                           "1 2 1 0 0 0\n"
                           "2 4 1 0 0 0\n"
                           "#\n"
                           "1 2\n");
  const Skeleton s = io::readTgf(p);
  ASSERT_EQ(s.boneCount(), 3);
  EXPECT_EQ(s.heads().row(0), Eigen::RowVector3d(0, 1, 0));
  EXPECT_EQ(s.tails().row(0), Eigen::RowVector3d(0, 2, 0));
  EXPECT_EQ(s.heads().row(1), Eigen::RowVector3d(0, 0, 0));
  EXPECT_EQ(s.tails().row(2), Eigen::RowVector3d(1, 1, 0));
  EXPECT_EQ(s.parents(), Eigen::Vector3i(1, -1, 1));
  EXPECT_EQ(s.roots(), std::vector<int>{1});
  EXPECT_EQ(io::readSkeleton(p).parents(), s.parents());  // chosen by extension
}

TEST(TgfFile, MalformedLinesNameFileLineAndProblem) {
  ScratchFolder dir;
  EXPECT_TRUE(throwsFileError([&] { io::readTgf(dir.write("a.tgf", "1 0 0\n#\n")); }, "a.tgf", 1,
                              "joint line must be 'index x y z'"));
  EXPECT_TRUE(throwsFileError([&] { io::readTgf(dir.write("b.tgf", "1 0 0 0\n1 1 1 1\n#\n")); }, "b.tgf", 2,
                              "joint 1 defined twice"));
  EXPECT_TRUE(throwsFileError([&] { io::readTgf(dir.write("c.tgf", "1 0 0 0\n2 0 0 1\n#\n1 3\n")); }, "c.tgf", 4,
                              "bone names a joint that is not defined"));
  EXPECT_TRUE(throwsFileError([&] { io::readTgf(dir.write("d.tgf", "1 0 0 0\n2 0 0 1\n#\n1\n")); }, "d.tgf", 4,
                              "bone line must be 'head tail [flags]'"));
  EXPECT_TRUE(throwsFileError([&] { io::readTgf(dir.write("e.tgf", "1 0 0 0\n2 0 0 x\n#\n1 2\n")); }, "e.tgf", 2,
                              "not a number: 'x'"));
  EXPECT_TRUE(throwsFileError([&] { io::readTgf(dir.write("f.tgf", "1 0 0 0\n2 0 0 1\n3 1 0 0\n#\n1 2\n3 2\n")); },
                              "f.tgf", 6, "two bones end at joint 2"));
  EXPECT_TRUE(throwsFileError([&] { io::readTgf(dir.write("g.tgf", "1 0 0 0\n2 0 0 1\n#\n")); }, "g.tgf", 0,
                              "no bones defined"));
  EXPECT_TRUE(throwsFileError([&] { io::readTgf(dir.write("h.tgf", "1 0 0 0\n2 0 0 0\n#\n1 2\n")); }, "h.tgf", 4,
                              "bone 0 has zero length"));
}

TEST(TgfFile, ByteOrderMarkAndEveryLineEndingReadLikeLf) {
  ScratchFolder dir;
  const std::string lf = "1 0 0 0\n2 0 1 0\n3 0 2 0\n4 1 1 0\n#\n2 3 1 0\n1 2 1 0\n2 4 1 0\n#\n";
  const Skeleton expected = io::readTgf(dir.write("lf.tgf", lf));
  ASSERT_EQ(expected.boneCount(), 3);
  for (const std::string& content : {"\xEF\xBB\xBF" + lf, withLineEnding(lf, "\r\n"), withLineEnding(lf, "\r")}) {
    SCOPED_TRACE(::testing::PrintToString(content));
    const Skeleton r = io::readTgf(dir.write("v.tgf", content));
    EXPECT_EQ(r.heads(), expected.heads());
    EXPECT_EQ(r.tails(), expected.tails());
    EXPECT_EQ(r.parents(), expected.parents());
  }
  // Line numbers of errors found while reading and after it, with CR only.
  EXPECT_TRUE(throwsFileError([&] { io::readTgf(dir.write("e.tgf", "1 0 0 0\r#\r1 7\r")); }, "e.tgf", 3,
                              "bone names a joint that is not defined"));
  EXPECT_TRUE(throwsFileError([&] { io::readTgf(dir.write("f.tgf", "1 0 0 0\r2 0 0 1\r3 1 0 0\r#\r1 2\r3 2\r")); },
                              "f.tgf", 6, "two bones end at joint 2"));
}

TEST(TgfFile, CycleThroughJointsIsReported) {
  ScratchFolder dir;
  // 1 -> 2 -> 1: bone 0 ends where bone 1 starts and vice versa.
  EXPECT_TRUE(throwsFileError([&] { io::readTgf(dir.write("cyc.tgf", "1 0 0 0\n2 0 0 1\n#\n1 2\n2 1\n")); }, "cyc.tgf",
                              4, "cycle through bones 0, 1"));
}
