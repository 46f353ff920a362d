// Text .dmat reading and writing: layout, round trips and every validation error.
#include <gtest/gtest.h>

#include <random>

#include "core_test_util.h"
#include "skinning/io/dmat.h"

using namespace skinning;
using skinning::test::TempDir;
using skinning::test::throwsFileError;

namespace {

// `text` (LF line endings) with each "\n" replaced by `ending`.
std::string withLineEnding(const std::string& text, const std::string& ending) {
  std::string out;
  for (char c : text) out += c == '\n' ? ending : std::string(1, c);
  return out;
}

}  // namespace

TEST(Dmat, ReadsHeaderColsRowsAndColumnMajorValues) {
  TempDir dir;
  const auto p = dir.write("m.dmat", "3 2\n1\n2\n3\n4\n5\n6\n");
  const Eigen::MatrixXd M = io::readDmat(p);
  ASSERT_EQ(M.rows(), 2);
  ASSERT_EQ(M.cols(), 3);
  Eigen::MatrixXd expected(2, 3);
  expected << 1, 3, 5, 2, 4, 6;
  EXPECT_EQ(M, expected);
}

TEST(Dmat, AcceptsAnyWhitespaceCrLfAndSignedExponents) {
  TempDir dir;
  const auto p = dir.write("m.dmat", "\n2 2\r\n+1.5e0\t-2E-1   3\r\n\r\n4.25e+1\r\n\n");
  const Eigen::MatrixXd M = io::readDmat(p);
  ASSERT_EQ(M.rows(), 2);
  ASSERT_EQ(M.cols(), 2);
  EXPECT_EQ(M(0, 0), 1.5);
  EXPECT_EQ(M(1, 0), -0.2);
  EXPECT_EQ(M(0, 1), 3.0);
  EXPECT_EQ(M(1, 1), 42.5);
}

TEST(Dmat, ByteOrderMarkAndEveryLineEndingReadLikeLf) {
  TempDir dir;
  Eigen::MatrixXd M(3, 4);
  M << 0.1, -2, 3e-5, 4, 5, 6.25, -7, 8, 9, 10, 11, 1.0 / 3.0;
  io::writeDmat(dir.path() / "lf.dmat", M);
  const std::string lf = skinning::test::readFile(dir.path() / "lf.dmat");
  ASSERT_EQ(io::readDmat(dir.path() / "lf.dmat"), M);
  std::string mixed;  // CR, CRLF and LF in turn
  int k = 0;
  const std::string endings[] = {"\r", "\r\n", "\n"};
  for (char c : lf) mixed += c != '\n' ? std::string(1, c) : endings[k++ % 3];
  const std::vector<std::pair<std::string, std::string>> variants = {
      {"bom.dmat", "\xEF\xBB\xBF" + lf},
      {"crlf.dmat", withLineEnding(lf, "\r\n")},
      {"cr.dmat", withLineEnding(lf, "\r")},
      {"bom-cr.dmat", "\xEF\xBB\xBF" + withLineEnding(lf, "\r")},
      {"mixed.dmat", mixed},
  };
  for (const auto& [name, content] : variants) {
    SCOPED_TRACE(name);
    EXPECT_EQ(io::readDmat(dir.write(name, content)), M);
  }
  // The integer reader too: a mark in front of the header used to make it "not an integer".
  const Eigen::MatrixXi I = io::readDmatInt(dir.write("h.dmat", std::string("\xEF\xBB\xBF") + "1 3\r-1\r0\r2\r"));
  EXPECT_EQ(I, Eigen::Vector3i(-1, 0, 2));
}

TEST(Dmat, ErrorLinesAreCountedInEveryLineEnding) {
  TempDir dir;
  for (const std::string ending : {"\n", "\r\n", "\r"}) {
    SCOPED_TRACE(::testing::PrintToString(ending));
    EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("e.dmat", withLineEnding("1 3\n1\nabc\n3\n", ending))); },
                                "e.dmat", 3, "not a number: 'abc'"));
    EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("t.dmat", withLineEnding("2 3\n1 2\n3 4\n5", ending))); },
                                "t.dmat", 4, "file ends after 5 of 6 values"));
    EXPECT_TRUE(
        throwsFileError([&] { io::readDmat(dir.write("b.dmat", "\xEF\xBB\xBF" + withLineEnding("\n\n", ending))); },
                        "b.dmat", 2, "empty file"));
  }
  // A byte-order mark alone is an empty file, not a header.
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("m.dmat", "\xEF\xBB\xBF")); }, "m.dmat", 0, "empty file"));
}

TEST(Dmat, DirectoryInPlaceOfTheFileIsAnError) {
  TempDir dir;
  std::filesystem::create_directory(dir.path() / "pose.dmat");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.path() / "pose.dmat"); }, "pose.dmat", 0,
                              "is a directory, expected a file"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmatInt(dir.path() / "pose.dmat"); }, "pose.dmat", 0,
                              "is a directory, expected a file"));
}

TEST(Dmat, EmptyMatrixWithRowsOrColumnsZero) {
  TempDir dir;
  const Eigen::MatrixXd M = io::readDmat(dir.write("m.dmat", "3 0\n"));
  EXPECT_EQ(M.rows(), 0);
  EXPECT_EQ(M.cols(), 3);
}

TEST(Dmat, WriteReadRoundTripIsExact) {
  TempDir dir;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  Eigen::MatrixXd M(17, 4);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = u(rng) / 3.0;
  M(0, 0) = 1e-300;
  M(1, 0) = -0.0;
  const auto p = dir.path() / "round.dmat";
  io::writeDmat(p, M);
  const Eigen::MatrixXd R = io::readDmat(p);
  ASSERT_EQ(R.rows(), M.rows());
  ASSERT_EQ(R.cols(), M.cols());
  EXPECT_EQ(R, M);  // 17 significant digits: bit-exact

  Eigen::MatrixXi I(5, 2);
  I << -1, 2, 3, 4, 2147483647, -2147483647, 0, 7, 8, 9;
  io::writeDmat(dir.path() / "int.dmat", I);
  EXPECT_EQ(io::readDmatInt(dir.path() / "int.dmat"), I);
}

TEST(Dmat, MissingFileNamesTheFile) {
  TempDir dir;
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.path() / "absent.dmat"); }, "absent.dmat", 0, "cannot open"));
}

TEST(Dmat, EmptyFileIsReported) {
  TempDir dir;
  const auto p = dir.write("empty.dmat", "\n  \n");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(p); }, "empty.dmat", 2, "empty file"));
}

TEST(Dmat, MalformedHeaders) {
  TempDir dir;
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("a.dmat", "3\n1 2 3\n")); }, "a.dmat", 1,
                              "header must be 'COLS ROWS', found 1 fields"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("b.dmat", "3 x\n")); }, "b.dmat", 1,
                              "not an integer: 'x'"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("c.dmat", "2.5 1\n1\n")); }, "c.dmat", 1,
                              "not an integer: '2.5'"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("d.dmat", "-1 3\n")); }, "d.dmat", 1, "negative"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("e.dmat", "0 0\n\x01\x02")); }, "e.dmat", 1,
                              "binary .dmat files are not supported"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("f.dmat", "99999999999 99999999999\n")); }, "f.dmat",
                              1, "implausibly large"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("g.dmat", "1 99999999999999999999999\n")); }, "g.dmat", 1,
                              "integer too large: '99999999999999999999999'"));
}

TEST(Dmat, NonNumberNamesLineAndToken) {
  TempDir dir;
  const auto p = dir.write("bad.dmat", "1 3\n1\nabc\n3\n");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(p); }, "bad.dmat", 3, "not a number: 'abc'"));
  const auto q = dir.write("glued.dmat", "1 2\n1,5\n2\n");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(q); }, "glued.dmat", 2, "not a number: '1,5'"));
  const auto r = dir.write("signs.dmat", "1 2\n+1\n+-1\n");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(r); }, "signs.dmat", 3, "not a number: '+-1'"));
  const auto s = dir.write("plus.dmat", "1 1\n+\n");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(s); }, "plus.dmat", 2, "not a number: '+'"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("header.dmat", "++1 1\n0\n")); }, "header.dmat", 1,
                              "not an integer: '++1'"));
}

TEST(Dmat, NanAndInfinityAreRejected) {
  TempDir dir;
  for (const char* bad : {"nan", "NaN", "-nan", "inf", "-Infinity", "1e400"}) {
    SCOPED_TRACE(bad);
    const auto p = dir.write("nan.dmat", std::string("1 2\n0.5\n") + bad + "\n");
    try {
      io::readDmat(p);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const FileError& e) {
      EXPECT_EQ(e.line(), 3) << e.what();
      const std::string what = e.what();
      EXPECT_TRUE(what.find("NaN or infinite") != std::string::npos || what.find("out of range") != std::string::npos)
          << what;
    }
  }
}

TEST(Dmat, TooFewValuesIsATruncation) {
  TempDir dir;
  const auto p = dir.write("short.dmat", "2 3\n1 2\n3 4\n5");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(p); }, "short.dmat", 4,
                              "file ends after 5 of 6 values (header says 2 columns x 3 rows)"));
}

TEST(Dmat, TooManyValuesIsAWrongCount) {
  TempDir dir;
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("long.dmat", "1 2\n1 2 3\n")); }, "long.dmat", 2,
                              "more values than the header's 2"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("tail.dmat", "1 2\n1\n2\n\n7\n")); }, "tail.dmat", 5,
                              "more values than the header's 2"));
}

TEST(Dmat, HugeHeaderWithFewValuesFailsWithoutAllocatingIt) {
  // 2e9 doubles would be 16 GB; the reader must report the truncation instead of
  // allocating the declared size up front (std::bad_alloc is not a skinning::Error).
  TempDir dir;
  const auto p = dir.write("huge.dmat", "1 2000000000\n1\n2\n3\n");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(p); }, "huge.dmat", 4, "file ends after 3 of 2000000000 values"));
}

TEST(Dmat, IntegerMatrixRejectsFractionsWithTheirLine) {
  TempDir dir;
  const auto p = dir.write("h.dmat", "1 3\n0\n2.5\n-1\n");
  EXPECT_TRUE(throwsFileError([&] { io::readDmatInt(p); }, "h.dmat", 3, "not an integer: '2.5'"));
  const auto q = dir.write("big.dmat", "1 1\n3e10\n");
  EXPECT_TRUE(throwsFileError([&] { io::readDmatInt(q); }, "big.dmat", 2, "3e10"));
  // Integers written in floating-point notation are fine.
  const Eigen::MatrixXi I = io::readDmatInt(dir.write("ok.dmat", "1 3\n-1\n2.0\n1e1\n"));
  EXPECT_EQ(I(0, 0), -1);
  EXPECT_EQ(I(1, 0), 2);
  EXPECT_EQ(I(2, 0), 10);
}

TEST(Dmat, ExpectShapeNamesExpectedAndFoundSizes) {
  EXPECT_NO_THROW(io::expectShape("x.dmat", 4, 3, 4, 3));
  EXPECT_NO_THROW(io::expectShape("x.dmat", 9, 3, -1, 3));
  EXPECT_TRUE(throwsFileError([] { io::expectShape("dir/x.dmat", 4, 2, 4, 3); }, "x.dmat", 0,
                              "expected a 4 x 3 matrix (rows x columns), found 4 x 2"));
  EXPECT_TRUE(throwsFileError([] { io::expectShape("x.dmat", 5, 3, -1, 4); }, "x.dmat", 0,
                              "any x 4 matrix (rows x columns), found 5 x 3"));
}

TEST(Dmat, WritingToAnUnwritablePathThrows) {
  TempDir dir;
  EXPECT_THROW(io::writeDmat(dir.path() / "no" / "such" / "dir.dmat", Eigen::MatrixXd(Eigen::MatrixXd::Zero(2, 2))), Error);
}
