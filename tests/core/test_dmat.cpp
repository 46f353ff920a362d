// .dmat reading and writing, text and binary: layout, round trips and every validation error.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <tuple>

// GCC 12 warns falsely (-Wrestrict) inside std::string's operator+
// in throwsFileError once this file has enough callers for it to stay out of line.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wrestrict"
#include "core_test_util.h"
#pragma GCC diagnostic pop
#include "skinning/io/dmat.h"

using namespace skinning;
using skinning::test::ScratchFolder;
using skinning::test::throwsFileError;

namespace {

// `text` (LF line endings) with each "\n" replaced by `ending`.
std::string withLineEnding(const std::string& text, const std::string& ending) {
  std::string out;
  for (char c : text) out += c == '\n' ? ending : std::string(1, c);
  return out;
}

// The 8 bytes of the IEEE 754 double with bit pattern `bits`, least significant
// first (the binary .dmat layout), built without the library's writer.
std::string littleEndian(std::uint64_t bits) {
  std::string bytes;
  for (int i = 0; i < 8; ++i, bits >>= 8) bytes += static_cast<char>(bits & 0xFF);
  return bytes;
}

std::string littleEndian(double value) { return littleEndian(std::bit_cast<std::uint64_t>(value)); }

// A binary .dmat of `rows` x `cols` values given column by column, by hand.
std::string binaryDmat(long long cols, long long rows, const std::vector<double>& columnMajor) {
  std::string s = "0 0\n" + std::to_string(cols) + " " + std::to_string(rows) + "\n";
  for (double v : columnMajor) s += littleEndian(v);
  return s;
}

// True when A and B have the same shape and the same bits in every value.
bool bitIdentical(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  if (A.rows() != B.rows() || A.cols() != B.cols()) return false;
  // Empty matrices may have null data(), which memcmp must not see.
  return A.size() == 0 || std::memcmp(A.data(), B.data(), static_cast<std::size_t>(A.size()) * sizeof(double)) == 0;
}

}  // namespace

TEST(Dmat, ReadsHeaderColsRowsAndColumnMajorValues) {
  ScratchFolder dir;
  const auto p = dir.write("m.dmat", "3 2\n1\n2\n3\n4\n5\n6\n");
  const Eigen::MatrixXd M = io::readDmat(p);
  ASSERT_EQ(M.rows(), 2);
  ASSERT_EQ(M.cols(), 3);
  Eigen::MatrixXd expected(2, 3);
  expected << 1, 3, 5, 2, 4, 6;
  EXPECT_EQ(M, expected);
}

TEST(Dmat, AcceptsAnyWhitespaceCrLfAndSignedExponents) {
  ScratchFolder dir;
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
  ScratchFolder dir;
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
  ScratchFolder dir;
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
  ScratchFolder dir;
  std::filesystem::create_directory(dir.path() / "pose.dmat");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.path() / "pose.dmat"); }, "pose.dmat", 0,
                              "is a directory, expected a file"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmatInt(dir.path() / "pose.dmat"); }, "pose.dmat", 0,
                              "is a directory, expected a file"));
}

TEST(Dmat, EmptyMatrixWithRowsOrColumnsZero) {
  ScratchFolder dir;
  const Eigen::MatrixXd M = io::readDmat(dir.write("m.dmat", "3 0\n"));
  EXPECT_EQ(M.rows(), 0);
  EXPECT_EQ(M.cols(), 3);
}

TEST(Dmat, WriteReadRoundTripIsExact) {
  ScratchFolder dir;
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
  ScratchFolder dir;
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.path() / "absent.dmat"); }, "absent.dmat", 0, "cannot open"));
}

TEST(Dmat, EmptyFileIsReported) {
  ScratchFolder dir;
  const auto p = dir.write("empty.dmat", "\n  \n");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(p); }, "empty.dmat", 2, "empty file"));
}

TEST(Dmat, MalformedHeaders) {
  ScratchFolder dir;
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("a.dmat", "3\n1 2 3\n")); }, "a.dmat", 1,
                              "header must be 'COLS ROWS', found 1 fields"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("b.dmat", "3 x\n")); }, "b.dmat", 1, "not an integer: 'x'"));
  EXPECT_TRUE(
      throwsFileError([&] { io::readDmat(dir.write("c.dmat", "2.5 1\n1\n")); }, "c.dmat", 1, "not an integer: '2.5'"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("d.dmat", "-1 3\n")); }, "d.dmat", 1, "negative"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("e.dmat", "0 0\n\x01\x02")); }, "e.dmat", 2,
                              "expected a second header line 'COLS ROWS' ending with LF"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("f.dmat", "99999999999 99999999999\n")); }, "f.dmat", 1,
                              "implausibly large"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("g.dmat", "1 99999999999999999999999\n")); }, "g.dmat", 1,
                              "integer too large: '99999999999999999999999'"));
}

TEST(Dmat, NonNumberNamesLineAndToken) {
  ScratchFolder dir;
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
  ScratchFolder dir;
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
  ScratchFolder dir;
  const auto p = dir.write("short.dmat", "2 3\n1 2\n3 4\n5");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(p); }, "short.dmat", 4,
                              "file ends after 5 of 6 values (header says 2 columns x 3 rows)"));
}

TEST(Dmat, TooManyValuesIsAWrongCount) {
  ScratchFolder dir;
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("long.dmat", "1 2\n1 2 3\n")); }, "long.dmat", 2,
                              "more values than the header's 2"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("tail.dmat", "1 2\n1\n2\n\n7\n")); }, "tail.dmat", 5,
                              "more values than the header's 2"));
}

TEST(Dmat, HugeHeaderWithFewValuesFailsWithoutAllocatingIt) {
  // 2e9 doubles would be 16 GB; the reader must report the truncation instead of
  // allocating the declared size up front (std::bad_alloc is not a skinning::Error).
  ScratchFolder dir;
  const auto p = dir.write("huge.dmat", "1 2000000000\n1\n2\n3\n");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(p); }, "huge.dmat", 4, "file ends after 3 of 2000000000 values"));
}

TEST(Dmat, IntegerMatrixRejectsFractionsWithTheirLine) {
  ScratchFolder dir;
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
  ScratchFolder dir;
  EXPECT_THROW(io::writeDmat(dir.path() / "no" / "such" / "dir.dmat", Eigen::MatrixXd(Eigen::MatrixXd::Zero(2, 2))),
               Error);
}

// ---------------------------------------------------------------------------
// Binary .dmat (libigl's writeDMAT(..., ascii = false)): "0 0\n", "COLS ROWS\n",
// then COLS*ROWS little-endian doubles, column-major.

TEST(DmatBinary, HandBuiltFileReadsColumnMajorLittleEndian) {
  ScratchFolder dir;
  // 3 rows x 2 columns; the bit patterns are spelled out, independent of the writer.
  std::string content = "0 0\n2 3\n";
  for (std::uint64_t bits : {0x3FF0000000000000ull,   // 1.0
                             0xC004000000000000ull,   // -2.5
                             0x3FB999999999999Aull,   // 0.1
                             0x8000000000000000ull,   // -0.0
                             0x0000000000000001ull,   // smallest subnormal
                             0x4090000000000000ull})  // 1024.0
    content += littleEndian(bits);
  ASSERT_EQ(content.size(), 8u + 6u * 8u);
  ASSERT_EQ(content.substr(8, 8), std::string("\0\0\0\0\0\0\xF0\x3F", 8));  // 1.0, least significant byte first
  const auto p = dir.write("hand.dmat", content);
  const Eigen::MatrixXd M = io::readDmat(p);
  ASSERT_EQ(M.rows(), 3);
  ASSERT_EQ(M.cols(), 2);
  EXPECT_EQ(M(0, 0), 1.0);
  EXPECT_EQ(M(1, 0), -2.5);
  EXPECT_EQ(M(2, 0), 0.1);
  EXPECT_EQ(M(0, 1), 0.0);
  EXPECT_TRUE(std::signbit(M(0, 1)));
  EXPECT_EQ(M(1, 1), std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(M(2, 1), 1024.0);
  // The writer produces exactly these bytes.
  io::writeDmatBinary(dir.path() / "written.dmat", M);
  EXPECT_EQ(skinning::test::readFile(dir.path() / "written.dmat"), content);
  std::ostringstream stream;
  io::writeDmatBinary(stream, M);
  EXPECT_EQ(stream.str(), content);
}

TEST(DmatBinary, DataBytesThatLookLikeLineBreaksAreNotSplit) {
  // Values whose bytes are LF, CR, spaces and tabs, and a first value starting with
  // LF right after the header: the data must be read as raw bytes.
  ScratchFolder dir;
  const std::uint64_t patterns[] = {0x09200D0A0D0A0D0Aull, 0x3FF000000000000Aull, 0x40000000000A0D0Dull,
                                    0x0A0A0A0A0A0A0A0Aull};
  std::string content = "0 0\n1 4\n";
  Eigen::VectorXd expected(4);
  for (int i = 0; i < 4; ++i) {
    content += littleEndian(patterns[i]);
    expected[i] = std::bit_cast<double>(patterns[i]);
  }
  EXPECT_TRUE(bitIdentical(io::readDmat(dir.write("lf.dmat", content)), expected));
  // A byte-order mark and blank lines before "0 0" are accepted as in text files.
  EXPECT_TRUE(bitIdentical(io::readDmat(dir.write("bom.dmat", "\xEF\xBB\xBF\n  \n" + content)), expected));
}

TEST(DmatBinary, RoundTripsOfTextAndBinaryAreExact) {
  ScratchFolder dir;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  Eigen::MatrixXd M(13, 5);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = u(rng) / 7.0;
  M(0, 0) = -0.0;
  M(1, 0) = std::numeric_limits<double>::denorm_min();
  M(2, 0) = std::numeric_limits<double>::max();
  M(3, 0) = std::numeric_limits<double>::lowest();
  M(4, 0) = std::numeric_limits<double>::min();
  M(5, 0) = 1.0 / 3.0;
  io::writeDmat(dir.path() / "text.dmat", M);
  io::writeDmatBinary(dir.path() / "binary.dmat", M);
  const Eigen::MatrixXd T = io::readDmat(dir.path() / "text.dmat");
  const Eigen::MatrixXd B = io::readDmat(dir.path() / "binary.dmat");
  EXPECT_EQ(T, M);
  EXPECT_TRUE(std::signbit(T(0, 0)));
  EXPECT_TRUE(bitIdentical(B, M));
  const std::string bytes = skinning::test::readFile(dir.path() / "binary.dmat");
  EXPECT_EQ(bytes.substr(0, 9), "0 0\n5 13\n");
  EXPECT_EQ(bytes.size(), 9u + 65u * 8u);

  // Shapes with a zero dimension, and the empty matrix.
  for (const auto& [rows, cols] : {std::pair{0, 3}, std::pair{4, 0}, std::pair{0, 0}, std::pair{1, 1}}) {
    SCOPED_TRACE(std::to_string(rows) + " x " + std::to_string(cols));
    const Eigen::MatrixXd Z = Eigen::MatrixXd::Constant(rows, cols, 2.5);
    io::writeDmatBinary(dir.path() / "z.dmat", Z);
    EXPECT_TRUE(bitIdentical(io::readDmat(dir.path() / "z.dmat"), Z));
  }
  // A text "0 0" with nothing after it is an empty matrix, as libigl reads it; so
  // the text writer's empty matrix reads back.
  io::writeDmat(dir.path() / "empty.dmat", Eigen::MatrixXd(0, 0));
  EXPECT_EQ(skinning::test::readFile(dir.path() / "empty.dmat"), "0 0\n");
  EXPECT_EQ(io::readDmat(dir.path() / "empty.dmat").size(), 0);
  EXPECT_EQ(io::readDmat(dir.write("e.dmat", "0 0\r\n\r\n  \n")).size(), 0);

  // Integer matrices go through doubles, as in libigl.
  Eigen::MatrixXi I(3, 2);
  I << -1, 2, 2147483647, -2147483647, 0, 7;
  io::writeDmatBinary(dir.path() / "int.dmat", I.cast<double>());
  EXPECT_EQ(io::readDmatInt(dir.path() / "int.dmat"), I);
}

TEST(DmatBinary, TruncatedDataIsAFileErrorAtEveryOffset) {
  ScratchFolder dir;
  Eigen::MatrixXd M(5, 3);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = 0.5 * static_cast<double>(i) - 3.0;
  io::writeDmatBinary(dir.path() / "full.dmat", M);
  const std::string full = skinning::test::readFile(dir.path() / "full.dmat");
  const std::size_t dataStart = std::string("0 0\n3 5\n").size();
  ASSERT_EQ(full.size(), dataStart + 15 * 8);
  for (std::size_t offset = 0; offset < full.size(); ++offset) {
    SCOPED_TRACE(offset);
    const auto p = dir.write("cut.dmat", full.substr(0, offset));
    if (offset == 3 || offset == 4) {  // "0 0", "0 0\n": an empty text matrix
      EXPECT_EQ(io::readDmat(p).size(), 0);
      continue;
    }
    if (offset < dataStart) {  // inside the headers: some error, never a crash
      EXPECT_THROW(io::readDmat(p), FileError);
      EXPECT_THROW(io::readDmatInt(p), FileError);
      continue;
    }
    const std::string problem = "binary .dmat data is truncated: expected 15 values (120 bytes), found " +
                                std::to_string(offset - dataStart) + " bytes (header says 3 columns x 5 rows)";
    EXPECT_TRUE(throwsFileError([&] { io::readDmat(p); }, "cut.dmat", 0, problem));
    EXPECT_TRUE(throwsFileError([&] { io::readDmatInt(p); }, "cut.dmat", 0, problem));
  }
  // A huge header on a short file is refused before anything is allocated (16 GB).
  EXPECT_TRUE(throwsFileError(
      [&] {
        io::readDmat(dir.write("huge.dmat", binaryDmat(1, 2000000000, {1, 2})));
      },
      "huge.dmat", 0, "expected 2000000000 values (16000000000 bytes), found 16 bytes"));
}

TEST(DmatBinary, TrailingBytesAreRefused) {
  ScratchFolder dir;
  const std::string content = binaryDmat(1, 2, {1.0, 2.0});
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("nl.dmat", content + "\n")); }, "nl.dmat", 0,
                              "binary .dmat has 1 bytes after its data: expected 2 values (16 bytes), found 17 bytes"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("more.dmat", content + littleEndian(3.0))); }, "more.dmat",
                              0, "has 8 bytes after its data"));
}

TEST(DmatBinary, NanAndInfinityAreRefused) {
  ScratchFolder dir;
  for (std::uint64_t bits : {0x7FF8000000000000ull, 0xFFF8000000000000ull, 0x7FF0000000000001ull, 0x7FF0000000000000ull,
                             0xFFF0000000000000ull}) {
    SCOPED_TRACE(bits);
    // 2 rows x 2 columns, the bad value at row 1, column 0 (the second value, byte 8 + 8).
    const std::string content =
        "0 0\n2 2\n" + littleEndian(1.0) + littleEndian(bits) + littleEndian(2.0) + littleEndian(3.0);
    const auto p = dir.write("nan.dmat", content);
    const std::string problem = "value at row 1, column 0 (counted from 0), byte offset 16, is NaN or infinite";
    EXPECT_TRUE(throwsFileError([&] { io::readDmat(p); }, "nan.dmat", 0, problem));
    EXPECT_TRUE(throwsFileError([&] { io::readDmatInt(p); }, "nan.dmat", 0, problem));
  }
}

TEST(DmatBinary, IntegerReaderRefusesNonIntegralValues) {
  ScratchFolder dir;
  const auto fraction = dir.write("f.dmat", binaryDmat(2, 1, {3.0, 2.5}));
  EXPECT_TRUE(throwsFileError([&] { io::readDmatInt(fraction); }, "f.dmat", 0,
                              "value at row 0, column 1 (counted from 0), byte offset 16, is not an integer: 2.5"));
  EXPECT_EQ(io::readDmat(fraction), Eigen::RowVector2d(3.0, 2.5));  // fine as doubles
  EXPECT_TRUE(throwsFileError([&] { io::readDmatInt(dir.write("big.dmat", binaryDmat(1, 1, {3e10}))); }, "big.dmat", 0,
                              "is not an integer: 30000000000"));
  EXPECT_TRUE(throwsFileError([&] { io::readDmatInt(dir.write("tiny.dmat", binaryDmat(1, 1, {1e-300}))); }, "tiny.dmat",
                              0, "is not an integer: 1"));
  EXPECT_EQ(io::readDmatInt(dir.write("ok.dmat", binaryDmat(1, 3, {-4.0, 0.0, 2147483647.0}))),
            Eigen::Vector3i(-4, 0, 2147483647));
}

TEST(DmatBinary, GarbageAfterTheBinaryMarkerIsRefused) {
  ScratchFolder dir;
  const std::string data = littleEndian(1.0) + littleEndian(2.0);
  const std::vector<std::tuple<std::string, std::string, int, std::string>> cases = {
      {"letters.dmat", "0 0\nabc 2\n" + data, 2, "binary .dmat: not an integer: 'abc'"},
      {"fraction.dmat", "0 0\n1 1.5\n" + data, 2, "binary .dmat: not an integer: '1.5'"},
      {"one.dmat", "0 0\n2\n" + data, 2, "second header must be 'COLS ROWS', found 1 fields"},
      {"three.dmat", "0 0\n1 2 3\n" + data, 2, "second header must be 'COLS ROWS', found 3 fields"},
      {"blank.dmat", "0 0\n\n1 2\n" + data, 2, "second header must be 'COLS ROWS', found 0 fields"},
      {"negative.dmat", "0 0\n-1 2\n" + data, 2, "binary .dmat: negative matrix size in header"},
      {"large.dmat", "0 0\n99999999999 99999999999\n" + data, 2, "implausibly large"},
      {"overflow.dmat", "0 0\n1 99999999999999999999999\n", 2, "integer too large: '99999999999999999999999'"},
      {"nolf.dmat", "0 0\n1 2", 2, "expected a second header line 'COLS ROWS' ending with LF"},
      {"binary.dmat", "0 0\n\x01\x02\x03", 2, "expected a second header line 'COLS ROWS' ending with LF"},
      {"long.dmat", "0 0\n" + std::string(300, '7') + "\n", 2, "ending with LF"},
      {"crlf1.dmat", "0 0\r\n1 2\n" + data, 1, "must end with a line feed (LF) alone"},
      {"crlf2.dmat", "0 0\n1 2\r\n" + data, 2, "must end with a line feed (LF) alone"},
      {"cr.dmat", "0 0\r1 2\r" + data, 1, "must end with a line feed (LF) alone"},
      {"later.dmat", "\n\n0 0\n1 x\n" + data, 4, "binary .dmat: not an integer: 'x'"},
  };
  for (const auto& [name, content, line, problem] : cases) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write(name, content)); }, name, line, problem));
    EXPECT_TRUE(throwsFileError([&] { io::readDmatInt(dir.write(name, content)); }, name, line, problem));
  }
  // A binary file converted to CRLF line endings (a text-mode transfer) is refused,
  // not read with shifted bytes.
  Eigen::MatrixXd M(2, 2);
  M << 1, 2, 3, 4;
  io::writeDmatBinary(dir.path() / "ok.dmat", M);
  const std::string converted = withLineEnding(skinning::test::readFile(dir.path() / "ok.dmat"), "\r\n");
  EXPECT_TRUE(throwsFileError([&] { io::readDmat(dir.write("converted.dmat", converted)); }, "converted.dmat", 1,
                              "a conversion to CRLF or CR line endings also corrupts the binary data"));
}

TEST(DmatBinary, WritingReplacesTheWholeFileOrThrows) {
  ScratchFolder dir;
  EXPECT_THROW(io::writeDmatBinary(dir.path() / "no" / "such" / "dir.dmat", Eigen::MatrixXd::Zero(2, 2)), Error);
  EXPECT_THROW(io::writeDmatBinary(dir.path(), Eigen::MatrixXd::Zero(1, 1)), Error);  // a directory
  // A longer old file leaves no bytes behind the new data.
  const auto p = dir.write("m.dmat", std::string(1000, '1'));
  io::writeDmatBinary(p, Eigen::MatrixXd::Constant(1, 1, 4.0));
  EXPECT_EQ(skinning::test::readFile(p), "0 0\n1 1\n" + littleEndian(4.0));
}
