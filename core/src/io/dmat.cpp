#include "skinning/io/dmat.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <vector>

#include "skinning/error.h"
#include "skinning/io/output_file.h"
#include "skinning/io/text_reader.h"

namespace skinning::io {
namespace {

// Largest matrix a text .dmat may declare; guards against garbage headers that
// would otherwise allocate absurd amounts of memory.
constexpr long long kMaxEntries = 1LL << 31;

// Reads the header and the values; with `integers`, every value must be an integer
// (reported at its line like any other malformed value).
Eigen::MatrixXd parseDmat(TextReader& reader, bool integers) {
  while (reader.nextLine() && reader.tokens().empty()) {
  }
  if (reader.tokens().empty()) reader.fail("empty file: expected a header 'COLS ROWS'");
  if (reader.tokens().size() != 2)
    reader.fail("header must be 'COLS ROWS', found " + std::to_string(reader.tokens().size()) + " fields");
  const long long cols = reader.toInteger(reader.tokens()[0]);
  const long long rows = reader.toInteger(reader.tokens()[1]);
  if (cols == 0 && rows == 0) reader.fail("binary .dmat files are not supported; write it as text");
  if (cols < 0 || rows < 0) reader.fail("negative matrix size in header");
  if (cols > 0 && rows > kMaxEntries / cols) reader.fail("matrix size in header is implausibly large");

  // Values are collected as they are read, so a garbage header on a short file
  // costs nothing: the matrix is only allocated once the values are all there.
  const long long total = rows * cols;
  std::vector<double> values;
  values.reserve(static_cast<std::size_t>(std::min(total, 1LL << 20)));
  while (static_cast<long long>(values.size()) < total && reader.nextLine()) {
    for (auto token : reader.tokens()) {
      if (static_cast<long long>(values.size()) == total)
        reader.fail("more values than the header's " + std::to_string(total));
      const double v = reader.toDouble(token);
      if (integers && (v != std::round(v) || std::abs(v) > 2147483647.0))
        reader.fail("not an integer: '" + std::string(token) + "'");
      values.push_back(v);
    }
  }
  if (static_cast<long long>(values.size()) < total)
    reader.fail("file ends after " + std::to_string(values.size()) + " of " + std::to_string(total) +
                " values (header says " + std::to_string(cols) + " columns x " + std::to_string(rows) + " rows)");
  while (reader.nextLine())
    if (!reader.tokens().empty())
      reader.fail("more values than the header's " + std::to_string(total));
  // Column-major, like the file.
  return Eigen::Map<const Eigen::MatrixXd>(values.data(), static_cast<Eigen::Index>(rows),
                                           static_cast<Eigen::Index>(cols));
}

template <typename Matrix>
void writeMatrix(std::ostream& out, const Matrix& M) {
  out << M.cols() << ' ' << M.rows() << '\n' << std::setprecision(17);
  for (Eigen::Index c = 0; c < M.cols(); ++c)
    for (Eigen::Index r = 0; r < M.rows(); ++r) out << M(r, c) << '\n';
}

}  // namespace

Eigen::MatrixXd readDmat(const std::filesystem::path& path) {
  TextReader reader(path);
  return parseDmat(reader, false);
}

Eigen::MatrixXi readDmatInt(const std::filesystem::path& path) {
  TextReader reader(path);
  return parseDmat(reader, true).cast<int>();
}

void expectShape(const std::filesystem::path& path, Eigen::Index rows, Eigen::Index cols,
                 Eigen::Index expectedRows, Eigen::Index expectedCols) {
  if ((expectedRows >= 0 && rows != expectedRows) || (expectedCols >= 0 && cols != expectedCols)) {
    auto dim = [](Eigen::Index d) { return d < 0 ? std::string("any") : std::to_string(d); };
    throw FileError(path.string(), 0,
                    "expected a " + dim(expectedRows) + " x " + dim(expectedCols) + " matrix (rows x columns), found " +
                        std::to_string(rows) + " x " + std::to_string(cols));
  }
}

void writeDmat(std::ostream& out, const Eigen::MatrixXd& M) { writeMatrix(out, M); }
void writeDmat(std::ostream& out, const Eigen::MatrixXi& M) { writeMatrix(out, M); }
void writeDmat(const std::filesystem::path& path, const Eigen::MatrixXd& M) {
  writeFileAtomically(path, [&](std::ostream& out) { writeMatrix(out, M); });
}
void writeDmat(const std::filesystem::path& path, const Eigen::MatrixXi& M) {
  writeFileAtomically(path, [&](std::ostream& out) { writeMatrix(out, M); });
}

}  // namespace skinning::io
