#pragma once
// libigl's .dmat matrices, text and binary.
//
// Text: a header line "COLS ROWS", then COLS*ROWS numbers in column-major order
// (any whitespace between them).
//
// Binary (libigl's writeDMAT(file, W, ascii = false)): the text line "0 0", then the
// text line "COLS ROWS", then COLS*ROWS little-endian IEEE 754 doubles (8 bytes each)
// in column-major order, with nothing after them. Both header lines end with a single
// LF byte ('\n'); the data starts right after the second one.
#include <filesystem>
#include <ostream>

#include <Eigen/Core>

namespace skinning::io {

// Reads a .dmat, text or binary (told apart by the first header: "0 0" is binary).
// Input: the file. Output: the ROWS x COLS matrix.
// Throws FileError (file, line, problem) on a missing file or a directory, and:
//   text:   a bad header, a non-number, NaN/Inf, too few values (truncation) or
//           trailing values, each at its line;
//   binary: a bad second header (at its line; also a header line ending in CR, the
//           mark of a text-mode conversion that corrupts the data), and, for the
//           whole file (line 0): data shorter than the header's COLS*ROWS*8 bytes
//           (the message gives the values expected and the bytes found), trailing
//           bytes after the data (refused: the header and the data disagree), or a
//           NaN/Inf value (named by row, column and byte offset).
// A text "0 0" header followed by nothing but whitespace is an empty 0 x 0 matrix
// (what writeDmat writes for one), as libigl reads it.
Eigen::MatrixXd readDmat(const std::filesystem::path& path);

// Same, for integer matrices (handles, indices): every value, text or binary, must
// be an integer in the range of int.
Eigen::MatrixXi readDmatInt(const std::filesystem::path& path);

// Checks that M has the given shape (a negative value accepts any size) and throws
// FileError(path, 0, "expected R x C matrix, found ...") otherwise.
void expectShape(const std::filesystem::path& path, Eigen::Index rows, Eigen::Index cols, Eigen::Index expectedRows,
                 Eigen::Index expectedCols);

// Writes M as a text .dmat with full double precision. The path versions are
// all-or-nothing (output_file.h) and throw Error naming the file on failure.
void writeDmat(const std::filesystem::path& path, const Eigen::MatrixXd& M);
void writeDmat(const std::filesystem::path& path, const Eigen::MatrixXi& M);
void writeDmat(std::ostream& out, const Eigen::MatrixXd& M);
void writeDmat(std::ostream& out, const Eigen::MatrixXi& M);

// Writes M as a binary .dmat (the layout above, bit-exact: readDmat returns M with
// every bit of every value, -0.0 and subnormals included). Values are written as
// they are; NaN and infinity are written too, but readDmat refuses them. The path
// version is all-or-nothing (output_file.h) and throws Error naming the file on
// failure; the stream version needs a stream that does not translate line endings.
void writeDmatBinary(const std::filesystem::path& path, const Eigen::MatrixXd& M);
void writeDmatBinary(std::ostream& out, const Eigen::MatrixXd& M);

}  // namespace skinning::io
