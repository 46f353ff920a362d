// OBJ reading: double precision in file order, face formats, rejected faces and
// every validation error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core_test_util.h"
#include "skinning/error.h"
#include "skinning/io/obj.h"
#include "skinning/synthetic.h"
#include "test_data.h"

using namespace skinning;
using skinning::test::ScratchFolder;
using skinning::test::throwsFileError;

namespace {

// An independent parse: the `v` lines' coordinates with strtod, and the `f` lines'
// vertex indices (0-based, before the first '/'), in file order.
struct PlainObj {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::vector<int>> f;
};

PlainObj parsePlain(const std::filesystem::path& path) {
  PlainObj obj;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) {
      const char* s = line.c_str() + 2;
      char* end = nullptr;
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) {
        p[k] = std::strtod(s, &end);
        s = end;
      }
      obj.v.push_back(p);
    } else if (line.rfind("f ", 0) == 0) {
      std::istringstream tokens(line.substr(2));
      std::string t;
      std::vector<int> face;
      while (tokens >> t) face.push_back(std::atoi(t.substr(0, t.find('/')).c_str()) - 1);
      obj.f.push_back(face);
    }
  }
  return obj;
}

void expectSameAsPlainParse(const std::filesystem::path& path) {
  const PlainObj plain = parsePlain(path);
  const io::ObjReadResult r = io::readObj(path);
  ASSERT_EQ(r.mesh.vertexCount(), static_cast<Eigen::Index>(plain.v.size()));
  Eigen::Index mismatches = 0;
  for (std::size_t i = 0; i < plain.v.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (r.mesh.V(static_cast<Eigen::Index>(i), k) != plain.v[i][k]) ++mismatches;  // bit-exact
  EXPECT_EQ(mismatches, 0) << "coordinates differing from strtod of the v lines";
  EXPECT_TRUE(r.rejectedFaces.empty());
  // Triangles in file order (all dataset faces are triangles).
  ASSERT_EQ(r.mesh.faceCount(), static_cast<Eigen::Index>(plain.f.size()));
  for (std::size_t f = 0; f < plain.f.size(); ++f) {
    ASSERT_EQ(plain.f[f].size(), 3u);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(r.mesh.F(static_cast<Eigen::Index>(f), k), plain.f[f][k]) << "face " << f;
  }
}

// `text` (LF line endings) with each "\n" replaced by `ending`.
std::string withLineEnding(const std::string& text, const std::string& ending) {
  std::string out;
  for (char c : text) out += c == '\n' ? ending : std::string(1, c);
  return out;
}

}  // namespace

TEST(Obj, PositionsInDoublePrecisionAndFileOrderWithTexturesAndNormals) {
  ScratchFolder dir;
  // Values that float would round (0.1234567890123456789 etc.), vt/vn between the
  // v lines, and every face syntax.
  const auto p = dir.write("mixed.obj",
                           "# comment\nmtllib x.mtl\no thing\n"
                           "v 0.12345678901234567 -1.0000000000000002 3e-310\n"
                           "vt 0.5 0.5\nvn 0 0 1\n"
                           "v 1.1 2.2 3.3\n"
                           "v -7.000000000000001 1e20 0.30000000000000004\n"
                           "vt 0 1\nvn 0 1 0\ns 1\ng group\nusemtl m\n"
                           "v 4 5 6\n"
                           "f 1/1/1 2/2/1 3/1/2\n"
                           "f 1//1 3//2 4//1\n"
                           "f 2/1 4/2 3/1\n");
  expectSameAsPlainParse(p);
  const io::ObjReadResult r = io::readObj(p);
  EXPECT_EQ(r.mesh.V(0, 0), 0.12345678901234567);
  EXPECT_NE(r.mesh.V(0, 0), static_cast<double>(static_cast<float>(0.12345678901234567)));
  EXPECT_EQ(r.mesh.V(0, 2), 3e-310);  // subnormal kept
  EXPECT_EQ(r.mesh.V(2, 2), 0.30000000000000004);
  Eigen::MatrixXi F(3, 3);
  F << 0, 1, 2, 0, 2, 3, 1, 3, 2;
  EXPECT_EQ(r.mesh.F, F);
}

TEST(Obj, BigVegasPositionsMatchAnIndependentStrtodParse) {
  SKINNING_REQUIRE_DATASET(vegas, "big_vegas");
  (void)vegas;
  const auto path = skinning::test::sharedDataDir() / "big_vegas" / "rest.obj";
  const PlainObj plain = parsePlain(path);
  ASSERT_EQ(plain.v.size(), 3504u);  // the count; faces there are `f a/b/c`
  expectSameAsPlainParse(path);
}

TEST(Obj, PolygonsAreSplitIntoFansAndNegativeIndicesAreRelative) {
  ScratchFolder dir;
  const auto p = dir.write("quad.obj",
                           "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
                           "f 1 2 3 4\n"
                           "f -5 -2 -1 -4\n");
  const io::ObjReadResult r = io::readObj(p);
  Eigen::MatrixXi F(4, 3);
  F << 0, 1, 2, 0, 2, 3, 1, 4, 5, 1, 5, 2;
  EXPECT_EQ(r.mesh.F, F);
  EXPECT_TRUE(r.rejectedFaces.empty());
}

TEST(Obj, FaceRepeatingAVertexIsRejectedWithItsLine) {
  ScratchFolder dir;
  const auto p = dir.write("rep.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 1 1 3\nf 2 4 3\n");
  WarningCollector warnings;
  const io::ObjReadResult r = io::readObj(p);
  EXPECT_EQ(r.mesh.vertexCount(), 4);  // nothing appended, nothing dropped
  ASSERT_EQ(r.rejectedFaces.size(), 1u);
  EXPECT_EQ(r.rejectedFaces[0].line, 6);
  EXPECT_EQ(r.rejectedFaces[0].reason, "repeats a vertex");
  ASSERT_EQ(r.mesh.faceCount(), 2);
  EXPECT_EQ(r.mesh.F.row(1), Eigen::RowVector3i(1, 3, 2));
  EXPECT_TRUE(warnings.contains(p.string() + ":6: face left out: repeats a vertex"));
}

TEST(Obj, NonManifoldFaceIsRejectedWithItsLine) {
  ScratchFolder dir;
  // Three triangles on the edge 1-2: the third makes it a complex edge.
  const auto p = dir.write("fan.obj",
                           "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\n"
                           "f 1 2 3\n"
                           "f 2 1 4\n"
                           "# the offending one\n"
                           "f 1 2 5\n");
  WarningCollector warnings;
  const io::ObjReadResult r = io::readObj(p);
  EXPECT_EQ(r.mesh.vertexCount(), 5);
  EXPECT_EQ(r.mesh.faceCount(), 2);
  ASSERT_EQ(r.rejectedFaces.size(), 1u);
  EXPECT_EQ(r.rejectedFaces[0].line, 9);
  EXPECT_NE(r.rejectedFaces[0].reason.find("non-manifold"), std::string::npos);
  EXPECT_TRUE(warnings.contains(":9: face left out"));
}

TEST(Obj, ZeroAreaFacesAreKeptButCounted) {
  ScratchFolder dir;
  const auto p = dir.write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 2 1 4\n");
  WarningCollector warnings;
  const io::ObjReadResult r = io::readObj(p);
  EXPECT_EQ(r.mesh.faceCount(), 2);
  EXPECT_EQ(r.zeroAreaFaces, 1);
  EXPECT_TRUE(warnings.contains("1 faces have zero area"));
}

TEST(Obj, MissingFile) {
  ScratchFolder dir;
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.path() / "nope.obj"); }, "nope.obj", 0, "cannot open file"));
}

TEST(Obj, MalformedVertexLines) {
  ScratchFolder dir;
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("a.obj", "v 0 0 0\nv 1 2\n")); }, "a.obj", 2,
                              "vertex needs 3 coordinates, found 2"));
  EXPECT_TRUE(
      throwsFileError([&] { io::readObj(dir.write("b.obj", "\n\nv 1 2 x3\n")); }, "b.obj", 3, "not a number: 'x3'"));
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("c.obj", "v 1 nan 0\n")); }, "c.obj", 1,
                              "NaN or infinite value: 'nan'"));
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("d.obj", "v 1 0 -inf\n")); }, "d.obj", 1, "NaN or infinite"));
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("e.obj", "v 1 0 1e999\n")); }, "e.obj", 1, "out of range"));
}

TEST(Obj, MalformedFaceLines) {
  ScratchFolder dir;
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("a.obj", tri + "f 1 2\n")); }, "a.obj", 4,
                              "face needs at least 3 vertices, found 2"));
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("b.obj", tri + "f 1 2 9\n")); }, "b.obj", 4,
                              "vertex index 9 out of range (3 vertices defined so far)"));
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("c.obj", tri + "f 0 1 2\n")); }, "c.obj", 4,
                              "vertex index 0 out of range"));
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("d.obj", tri + "f -4 1 2\n")); }, "d.obj", 4,
                              "vertex index -4 out of range"));
  EXPECT_TRUE(
      throwsFileError([&] { io::readObj(dir.write("e.obj", tri + "f 1 2 x\n")); }, "e.obj", 4, "not an integer: 'x'"));
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("f.obj", tri + "f 1 /2/2 3\n")); }, "f.obj", 4,
                              "face entry '/2/2' has no vertex index"));
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("g.obj", tri + "f 1 2 3.5\n")); }, "g.obj", 4,
                              "not an integer: '3.5'"));
  // A face may only name vertices defined above it.
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("h.obj", "v 0 0 0\nf 1 2 3\nv 1 0 0\nv 0 1 0\n")); }, "h.obj",
                              2, "vertex index 2 out of range (1 vertices defined so far)"));
}

TEST(Obj, ByteOrderMarkAndEveryLineEndingReadLikeLf) {
  ScratchFolder dir;
  const SyntheticCharacter tube = makeTube(TubeOptions{.bones = 2, .ringsPerBone = 2, .sides = 4});
  io::writeObj(dir.path() / "lf.obj", tube.character.mesh.V, tube.character.mesh.F);
  // The first statement is a `v` line, the one a byte-order mark used to hide;
  // a rejected face at the end checks the line numbers too.
  const std::string lf = skinning::test::readFile(dir.path() / "lf.obj") + "# end\nvt 0 0\nf 1/1 1/1 2/1\n";
  ASSERT_EQ(lf.rfind("v ", 0), 0u);
  WarningCollector quiet;
  const io::ObjReadResult expected = io::readObj(dir.write("lf.obj", lf));
  ASSERT_EQ(expected.mesh.V, tube.character.mesh.V);
  ASSERT_EQ(expected.rejectedFaces.size(), 1u);
  const std::string endings[] = {"\n", "\r\n", "\r"};
  std::string mixed;  // LF, CRLF and CR in turn
  int k = 0;
  for (char c : lf) mixed += c != '\n' ? std::string(1, c) : endings[k++ % 3];
  const std::vector<std::pair<std::string, std::string>> variants = {
      {"bom.obj", "\xEF\xBB\xBF" + lf},
      {"crlf.obj", withLineEnding(lf, "\r\n")},
      {"cr.obj", withLineEnding(lf, "\r")},
      {"bom-cr.obj", "\xEF\xBB\xBF" + withLineEnding(lf, "\r")},
      {"mixed.obj", mixed},
      {"no-final-break.obj", withLineEnding(lf.substr(0, lf.size() - 1), "\r\n")},
  };
  for (const auto& [name, content] : variants) {
    SCOPED_TRACE(name);
    const io::ObjReadResult r = io::readObj(dir.write(name, content));
    EXPECT_EQ(r.mesh.V, expected.mesh.V);
    EXPECT_EQ(r.mesh.F, expected.mesh.F);
    ASSERT_EQ(r.rejectedFaces.size(), 1u);
    EXPECT_EQ(r.rejectedFaces[0].line, expected.rejectedFaces[0].line);
  }
}

TEST(Obj, ErrorLinesAreCountedInEveryLineEnding) {
  ScratchFolder dir;
  const std::string lf = "v 0 0 0\n\nv 1 x 0\nv 0 1 0\n";
  for (const std::string ending : {"\n", "\r\n", "\r"}) {
    SCOPED_TRACE(::testing::PrintToString(ending));
    EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("e.obj", withLineEnding(lf, ending))); }, "e.obj", 3,
                                "not a number: 'x'"));
    EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("e.obj", "\xEF\xBB\xBF" + withLineEnding(lf, ending))); },
                                "e.obj", 3, "not a number: 'x'"));
  }
  // "\r\r\n" is two breaks (a CR, then a CRLF); "\n\r" is two as well.
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("f.obj", "v 0 0 0\r\r\nv 1 x 0\n")); }, "f.obj", 3,
                              "not a number: 'x'"));
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("g.obj", "v 0 0 0\n\rv 1 x 0\n")); }, "g.obj", 3,
                              "not a number: 'x'"));
  // A byte-order mark in front of the first vertex no longer hides it.
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.write("h.obj", "\xEF\xBB\xBFv 0 0 0\nv 1 2\n")); }, "h.obj", 2,
                              "vertex needs 3 coordinates, found 2"));
  EXPECT_EQ(io::readObj(dir.write("i.obj", "\xEF\xBB\xBFv 0 0 0\n")).mesh.vertexCount(), 1);
  // Only a byte-order mark at the start is one: elsewhere it is an unknown token.
  EXPECT_EQ(io::readObj(dir.write("j.obj", "v 0 0 0\n\xEF\xBB\xBFv 0 0 0\n")).mesh.vertexCount(), 1);
}

TEST(Obj, Utf16AndDirectoriesAreRefused) {
  ScratchFolder dir;
  std::string utf16le = "\xFF\xFE";  // "v 1" as Windows tools write it: a mark, two bytes per character
  for (char c : std::string("v 1\n")) utf16le += std::string(1, c) + '\0';
  EXPECT_TRUE(
      throwsFileError([&] { io::readObj(dir.write("u.obj", utf16le)); }, "u.obj", 0, "UTF-16 text is not supported"));
  std::filesystem::create_directory(dir.path() / "d.obj");
  EXPECT_TRUE(
      throwsFileError([&] { io::readObj(dir.path() / "d.obj"); }, "d.obj", 0, "is a directory, expected a file"));
}

TEST(Obj, EmptyFileGivesAnEmptyMesh) {
  ScratchFolder dir;
  const io::ObjReadResult r = io::readObj(dir.write("empty.obj", ""));
  EXPECT_EQ(r.mesh.vertexCount(), 0);
  EXPECT_EQ(r.mesh.faceCount(), 0);
}

TEST(Obj, WriteReadRoundTripIsExactAndKeepsOrder) {
  ScratchFolder dir;
  const SyntheticCharacter tube = makeTube();
  const Mesh& m = tube.character.mesh;
  const auto p = dir.path() / "tube.obj";
  io::writeObj(p, m.V, m.F);
  const io::ObjReadResult r = io::readObj(p);
  EXPECT_EQ(r.mesh.V, m.V);
  EXPECT_EQ(r.mesh.F, m.F);
  EXPECT_TRUE(r.rejectedFaces.empty());  // the tube is a closed, consistently oriented manifold
  EXPECT_EQ(r.zeroAreaFaces, 0);
}

TEST(Obj, WritesPolylinesAsLStatements) {
  ScratchFolder dir;
  Eigen::MatrixXd V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  Eigen::MatrixXi E(2, 2);
  E << 0, 1, 1, 2;
  const auto p = dir.path() / "lines.obj";
  io::writeObj(p, V, Eigen::MatrixXi(0, 3), E);
  const std::string text = skinning::test::readFile(p);
  EXPECT_NE(text.find("l 1 2\nl 2 3\n"), std::string::npos) << text;
  EXPECT_EQ(io::readObj(p).mesh.V, V);  // `l` lines are ignored on reading
}

// Files over 8 MB are parsed in pieces in parallel: the result, the line numbers
// of errors and relative indices must be those of a serial read, whatever
// line endings the pieces start and end with.
TEST(Obj, LargeFilesReadInParallelPiecesExactlyLikeSmallOnes) {
  ScratchFolder dir;
  const int rows = 700, cols = 700;  // 490k vertices, ~14 MB of text
  std::string text = "\xEF\xBB\xBF# grid\r\n";
  const char* endings[] = {"\n", "\r\n", "\r"};
  int line = 1;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      text += "v " + std::to_string(c * 0.1) + " " + std::to_string(r * 0.3 + 1e-7) + " 0" + endings[(r + c) % 3];
      ++line;
    }
  Eigen::Index faces = 0;
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < cols; ++c) {
      const int a = r * cols + c + 1;
      // absolute, then relative indices (-1 is the last vertex: the last row's end)
      text += "f " + std::to_string(a) + " " + std::to_string(a + 1) + " " + std::to_string(a + cols + 1) + "\n";
      const long long total = static_cast<long long>(rows) * cols;
      text += "f " + std::to_string(a - total - 1) + " " + std::to_string(a + cols + 1 - total - 1) + " " +
              std::to_string(a + cols - total - 1) + endings[c % 3];
      faces += 2;
    }
  ASSERT_GT(text.size(), 12u << 20);
  {
    std::ofstream out(dir.path() / "big.obj", std::ios::binary);
    out << text;
  }
  const io::ObjReadResult r = io::readObj(dir.path() / "big.obj");
  ASSERT_EQ(r.mesh.vertexCount(), rows * cols);
  ASSERT_EQ(r.mesh.faceCount(), faces);
  EXPECT_TRUE(r.rejectedFaces.empty());
  for (int k : {0, cols + 3, rows * cols - 1}) {
    EXPECT_EQ(r.mesh.V(k, 0), std::stod(std::to_string((k % cols) * 0.1)));
    EXPECT_EQ(r.mesh.V(k, 1), std::stod(std::to_string((k / cols) * 0.3 + 1e-7)));
  }
  EXPECT_EQ(r.mesh.F.row(1), Eigen::RowVector3i(0, cols + 1, cols));
  EXPECT_EQ(r.mesh.F.row(faces - 1), Eigen::RowVector3i(rows * cols - cols - 2, rows * cols - 1, rows * cols - 2));

  // An error deep in the file (a later piece) names its line as a serial read would.
  const std::size_t at = text.size() - 1000;
  const std::size_t lineStart = text.rfind('\n', at) + 1;
  const int errorLine = 1 + static_cast<int>(std::count(text.begin(), text.begin() + lineStart, '\n')) +
                        static_cast<int>(std::count(text.begin(), text.begin() + lineStart, '\r')) -
                        static_cast<int>([&] {
                          std::size_t crlf = 0;
                          for (std::size_t i = 0; i + 1 < lineStart; ++i)
                            crlf += text[i] == '\r' && text[i + 1] == '\n';
                          return crlf;
                        }());
  std::string broken = text;
  broken.insert(lineStart, "f 1 2 x\n");
  {
    std::ofstream out(dir.path() / "broken.obj", std::ios::binary);
    out << broken;
  }
  EXPECT_TRUE(throwsFileError([&] { io::readObj(dir.path() / "broken.obj"); }, "broken.obj", errorLine, "'x'"));
}
