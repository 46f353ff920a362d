#pragma once
// libigl's text .dmat matrices: a header line "COLS ROWS", then COLS*ROWS numbers
// in column-major order (any whitespace between them).
#include <filesystem>
#include <ostream>

#include <Eigen/Core>

namespace skinning::io {

// Reads a text .dmat. Throws FileError (file, line, problem) on a missing file, a bad
// header, a non-number, NaN/Inf, too few values (truncation) or trailing values.
// Binary .dmat files (header "0 0") are reported as unsupported.
Eigen::MatrixXd readDmat(const std::filesystem::path& path);

// Same, for integer matrices (handles, indices): every value must be an integer.
Eigen::MatrixXi readDmatInt(const std::filesystem::path& path);

// Checks that M has the given shape (a negative value accepts any size) and throws
// FileError(path, 0, "expected R x C matrix, found ...") otherwise.
void expectShape(const std::filesystem::path& path, Eigen::Index rows, Eigen::Index cols,
                 Eigen::Index expectedRows, Eigen::Index expectedCols);

// Writes M as a text .dmat with full double precision. The path versions are
// all-or-nothing (output_file.h) and throw Error naming the file on failure.
void writeDmat(const std::filesystem::path& path, const Eigen::MatrixXd& M);
void writeDmat(const std::filesystem::path& path, const Eigen::MatrixXi& M);
void writeDmat(std::ostream& out, const Eigen::MatrixXd& M);
void writeDmat(std::ostream& out, const Eigen::MatrixXi& M);

}  // namespace skinning::io
