#include "skinning/io/dmat.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

#include "mapped_file.h"
#include "skinning/error.h"
#include "skinning/io/number_parsing.h"
#include "skinning/io/output_file.h"
#include "skinning/io/text_reader.h"
#include "text_output.h"

namespace skinning::io {
namespace {

// Largest matrix a .dmat may declare; guards against garbage headers that would
// otherwise allocate absurd amounts of memory.
constexpr long long kMaxEntries = 1LL << 31;

static_assert(std::numeric_limits<double>::is_iec559 && sizeof(double) == 8,
              "binary .dmat files hold IEEE 754 doubles");

// Bytes of one value of a binary .dmat.
constexpr std::size_t kValueBytes = 8;
// Longest second header line "COLS ROWS" of a binary .dmat looked for (two 64-bit
// numbers and generous spacing); beyond it the line is garbage, not a header.
constexpr std::size_t kMaxHeaderLine = 256;

// The whole file as bytes. Input: the path. Output: its content. Throws
// FileError(path, 0, ...) as TextReader does: a directory, a file that cannot be
// opened or read.
bool isFieldSpace(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }

// The whitespace-separated fields of one line (no line breaks in `line`), split
// like TextReader splits them.
std::vector<std::string_view> splitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isFieldSpace(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !isFieldSpace(line[i])) ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

// The "0 0" first header of a binary .dmat: the 1-based line it is on and the
// offset of the byte that ends it (std::string::npos at the end of the file).
struct BinaryMarker {
  int line;
  std::size_t lineEnd;
};

// Finds the first non-blank line exactly as TextReader would (after a UTF-8
// byte-order mark, lines ended by LF, CRLF or CR) and tells whether it is the
// binary marker: two integer fields, both 0. Input: the file content. Output: the
// marker, or nothing for a text file (whose errors the text parser reports).
std::optional<BinaryMarker> findBinaryMarker(std::string_view content) {
  std::size_t pos = content.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  int line = 1;
  for (; pos < content.size(); ++pos) {
    const char c = content[pos];
    if (c == '\n' || (c == '\r' && content.compare(pos + 1, 1, "\n") != 0)) {
      ++line;
    } else if (c != '\r' && !isFieldSpace(c)) {
      break;
    }
  }
  if (pos == content.size()) return std::nullopt;
  const std::size_t end = content.find_first_of("\r\n", pos);
  const auto fields = splitFields(std::string_view(content).substr(pos, end == std::string::npos ? end : end - pos));
  if (fields.size() != 2) return std::nullopt;
  long long cols = -1, rows = -1;
  if (parseInteger(fields[0], cols) != NumberStatus::Ok || parseInteger(fields[1], rows) != NumberStatus::Ok ||
      cols != 0 || rows != 0)
    return std::nullopt;
  return BinaryMarker{line, end};
}

// The header's shape in messages: "header says C columns x R rows".
std::string headerShape(long long cols, long long rows) {
  return "header says " + std::to_string(cols) + " columns x " + std::to_string(rows) + " rows";
}

// Parses a binary .dmat whose "0 0" line is `marker`: the second header line, then
// the raw bytes (never split into lines). Input: the file's name (for messages),
// content and marker; with `integers`, every value must be an integer of int's
// range. Output: the matrix. Throws FileError as readDmat documents.
Eigen::MatrixXd parseBinaryDmat(const std::string& name, std::string_view content, const BinaryMarker& marker,
                                bool integers) {
  auto fail = [&](int line, const std::string& message) { throw FileError(name, line, message); };
  const std::string lineFeedOnly =
      "binary .dmat header lines must end with a line feed (LF) alone, found a carriage return (CR): a conversion "
      "to CRLF or CR line endings also corrupts the binary data";
  // Nothing but whitespace after "0 0": an empty text matrix (libigl reads it so).
  if (marker.lineEnd == std::string::npos ||
      content.find_first_not_of(" \t\v\f\r\n", marker.lineEnd) == std::string::npos)
    return Eigen::MatrixXd(0, 0);
  if (content[marker.lineEnd] == '\r') fail(marker.line, lineFeedOnly);

  const int headerLine = marker.line + 1;
  const std::size_t headerStart = marker.lineEnd + 1;
  const std::size_t headerEnd = std::string_view(content).substr(headerStart, kMaxHeaderLine).find('\n');
  if (headerEnd == std::string::npos)
    fail(headerLine, "binary .dmat (first header '0 0'): expected a second header line 'COLS ROWS' ending with LF");
  std::string_view header = std::string_view(content).substr(headerStart, headerEnd);
  if (!header.empty() && header.back() == '\r') fail(headerLine, lineFeedOnly);
  const auto fields = splitFields(header);
  if (fields.size() != 2)
    fail(headerLine,
         "binary .dmat: second header must be 'COLS ROWS', found " + std::to_string(fields.size()) + " fields");
  long long dims[2] = {0, 0};
  for (int i = 0; i < 2; ++i) {
    const NumberStatus status = parseInteger(fields[i], dims[i]);
    if (status != NumberStatus::Ok) fail(headerLine, "binary .dmat: " + describe(status, fields[i], true));
  }
  const long long cols = dims[0], rows = dims[1];
  if (cols < 0 || rows < 0) fail(headerLine, "binary .dmat: negative matrix size in header");
  if (cols > 0 && rows > kMaxEntries / cols)
    fail(headerLine, "binary .dmat: matrix size in header is implausibly large");

  // The size is checked before anything is allocated, so a garbage header costs nothing.
  const long long total = rows * cols;
  const std::size_t dataStart = headerStart + headerEnd + 1;
  const std::size_t found = content.size() - dataStart;
  const std::size_t expected = static_cast<std::size_t>(total) * kValueBytes;
  const std::string counts = "expected " + std::to_string(total) + " values (" + std::to_string(expected) +
                             " bytes), found " + std::to_string(found) + " bytes (" + headerShape(cols, rows) + ")";
  if (found < expected) fail(0, "binary .dmat data is truncated: " + counts);
  // Trailing bytes are refused, not ignored as libigl does: the header and the data
  // disagree, so neither can be trusted (a wrong header, two files glued together).
  if (found > expected)
    fail(0, "binary .dmat has " + std::to_string(found - expected) + " bytes after its data: " + counts);

  Eigen::MatrixXd M(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  const auto* bytes = reinterpret_cast<const unsigned char*>(content.data() + dataStart);
  for (long long k = 0; k < total; ++k) {
    // Little-endian whatever the machine's byte order.
    std::uint64_t bits = 0;
    for (std::size_t b = kValueBytes; b-- > 0;) bits = (bits << 8) | bytes[k * kValueBytes + b];
    const double v = std::bit_cast<double>(bits);
    auto where = [&] {
      return "value at row " + std::to_string(k % rows) + ", column " + std::to_string(k / rows) +
             " (counted from 0), byte offset " + std::to_string(dataStart + k * kValueBytes);
    };
    if (!std::isfinite(v)) fail(0, "binary .dmat " + where() + ", is NaN or infinite");
    if (integers && (v != std::round(v) || std::abs(v) > 2147483647.0)) {
      std::ostringstream text;
      text << std::setprecision(17) << v;
      fail(0, "binary .dmat " + where() + ", is not an integer: " + text.str());
    }
    M.data()[k] = v;  // column-major, like the file
  }
  return M;
}

// Reads the header and the values of a text .dmat; with `integers`, every value must be an integer
// (reported at its line like any other malformed value).
Eigen::MatrixXd parseDmat(TextReader& reader, bool integers) {
  while (reader.nextLine() && reader.tokens().empty()) {
  }
  if (reader.tokens().empty()) reader.fail("empty file: expected a header 'COLS ROWS'");
  if (reader.tokens().size() != 2)
    reader.fail("header must be 'COLS ROWS', found " + std::to_string(reader.tokens().size()) + " fields");
  const long long cols = reader.toInteger(reader.tokens()[0]);
  const long long rows = reader.toInteger(reader.tokens()[1]);
  // "0 0" (binary) never gets here: readAnyDmat hands those files to parseBinaryDmat.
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
    if (!reader.tokens().empty()) reader.fail("more values than the header's " + std::to_string(total));
  // Column-major, like the file.
  return Eigen::Map<const Eigen::MatrixXd>(values.data(), static_cast<Eigen::Index>(rows),
                                           static_cast<Eigen::Index>(cols));
}

// One value per line, column-major; doubles in their shortest exact form.
template <typename Matrix>
void writeMatrix(std::ostream& out, const Matrix& M) {
  out << M.cols() << ' ' << M.rows() << '\n';
  detail::writeItems(out, M.size(), [&](std::string& t, std::int64_t k) {
    using Value = typename Matrix::Scalar;
    if constexpr (std::is_floating_point_v<Value>)
      detail::appendNumber(t, static_cast<double>(M.data()[k]));  // column-major storage
    else
      detail::appendNumber(t, static_cast<long long>(M.data()[k]));
    t += '\n';
  });
}

void writeBinaryMatrix(std::ostream& out, const Eigen::MatrixXd& M) {
  out << "0 0\n" << std::to_string(M.cols()) << ' ' << std::to_string(M.rows()) << '\n';
  // In chunks, so a large matrix is not copied whole.
  constexpr Eigen::Index kChunk = 8192;
  std::string chunk;
  for (Eigen::Index start = 0; start < M.size(); start += kChunk) {
    const Eigen::Index n = std::min(kChunk, M.size() - start);
    chunk.resize(static_cast<std::size_t>(n) * kValueBytes);
    for (Eigen::Index k = 0; k < n; ++k) {
      std::uint64_t bits = std::bit_cast<std::uint64_t>(M.data()[start + k]);  // column-major storage
      for (std::size_t b = 0; b < kValueBytes; ++b, bits >>= 8)
        chunk[static_cast<std::size_t>(k) * kValueBytes + b] = static_cast<char>(bits & 0xFF);
    }
    out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
  }
}

// Loads the file once and parses it as binary or text, as its first header says.
Eigen::MatrixXd readAnyDmat(const std::filesystem::path& path, bool integers) {
  const detail::FileBytes file = detail::readFileBytes(path, path.string(), true);
  if (const auto marker = findBinaryMarker(file.bytes))
    return parseBinaryDmat(path.string(), file.bytes, *marker, integers);
  TextReader reader(path.string(), file.bytes, 0);  // the bytes stay mapped while `file` lives
  return parseDmat(reader, integers);
}

}  // namespace

Eigen::MatrixXd readDmat(const std::filesystem::path& path) { return readAnyDmat(path, false); }

Eigen::MatrixXi readDmatInt(const std::filesystem::path& path) { return readAnyDmat(path, true).cast<int>(); }

void expectShape(const std::filesystem::path& path, Eigen::Index rows, Eigen::Index cols, Eigen::Index expectedRows,
                 Eigen::Index expectedCols) {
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

void writeDmatBinary(std::ostream& out, const Eigen::MatrixXd& M) { writeBinaryMatrix(out, M); }
void writeDmatBinary(const std::filesystem::path& path, const Eigen::MatrixXd& M) {
  writeFileAtomically(path, [&](std::ostream& out) { writeBinaryMatrix(out, M); });
}

}  // namespace skinning::io
