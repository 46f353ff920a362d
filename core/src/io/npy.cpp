#include "skinning/io/npy.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "skinning/error.h"
#include "skinning/io/output_file.h"

namespace skinning::io {
namespace {

static_assert(sizeof(double) == 8 && sizeof(float) == 4, "IEEE 754 types expected");

bool littleEndian() {
  const std::uint16_t one = 1;
  unsigned char byte;
  std::memcpy(&byte, &one, 1);
  return byte == 1;
}

template <class T>
void appendRows(std::ostream& out, const Eigen::MatrixXd& M) {
  // Row-major conversion in blocks, so each write is large and the buffer small.
  const Eigen::Index cols = M.cols();
  constexpr Eigen::Index kBlock = 8192;
  std::vector<T> buffer(static_cast<std::size_t>(kBlock * cols));
  for (Eigen::Index r0 = 0; r0 < M.rows(); r0 += kBlock) {
    const Eigen::Index rows = std::min(kBlock, M.rows() - r0);
    for (Eigen::Index r = 0; r < rows; ++r)
      for (Eigen::Index c = 0; c < cols; ++c) buffer[r * cols + c] = static_cast<T>(M(r0 + r, c));
    out.write(reinterpret_cast<const char*>(buffer.data()), static_cast<std::streamsize>(rows * cols * sizeof(T)));
  }
}

}  // namespace

std::string npyHeader(NpyType type, const std::vector<std::int64_t>& shape) {
  std::string dict =
      std::string("{'descr': '") + (type == NpyType::Float64 ? "<f8" : "<f4") + "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < shape.size(); ++i) dict += (i > 0 ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) dict += ",";  // Python's one-element tuple
  dict += "), }";
  // magic (6) + version (2) + length (2) + dict + padding + '\n' = multiple of 64
  const std::size_t unpadded = 10 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict += '\n';
  std::string header = "\x93NUMPY";
  header += '\x01';
  header += '\x00';
  header += static_cast<char>(dict.size() & 0xff);
  header += static_cast<char>((dict.size() >> 8) & 0xff);
  return header + dict;
}

void writeNpyRows(std::ostream& out, const Eigen::MatrixXd& M, NpyType type) {
  if (!littleEndian()) throw Error(".npy output is only implemented on little-endian machines");
  if (type == NpyType::Float64)
    appendRows<double>(out, M);
  else
    appendRows<float>(out, M);
}

void writeNpy(const std::filesystem::path& path, const Eigen::MatrixXd& M, NpyType type) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << npyHeader(type, {M.rows(), M.cols()});
    writeNpyRows(out, M, type);
  });
}

void writeNpyFrames(const std::filesystem::path& path, std::int64_t frames, Eigen::Index rows, NpyType type,
                    const std::function<void(std::int64_t, Eigen::MatrixXd&)>& frame) {
  if (frames < 0) throw Error(path.string() + ": negative frame count");
  writeFileAtomically(path, [&](std::ostream& out) {
    out << npyHeader(type, {frames, rows, 3});
    Eigen::MatrixXd V;
    for (std::int64_t i = 0; i < frames; ++i) {
      frame(i, V);
      if (V.rows() != rows || V.cols() != 3)
        throw Error(path.string() + ": frame " + std::to_string(i) + " is " + std::to_string(V.rows()) + " x " +
                    std::to_string(V.cols()) + ", expected " + std::to_string(rows) + " x 3");
      writeNpyRows(out, V, type);
    }
  });
}

void writeNpyFramesFloat(const std::filesystem::path& path, std::int64_t frames, Eigen::Index rows,
                         const std::function<void(std::int64_t, Eigen::Ref<PositionsF>)>& frame) {
  if (frames < 0) throw Error(path.string() + ": negative frame count");
  if (!littleEndian()) throw Error(".npy output is only implemented on little-endian machines");
  writeFileAtomically(path, [&](std::ostream& out) {
    out << npyHeader(NpyType::Float32, {frames, rows, 3});
    PositionsF V(rows, 3);
    for (std::int64_t i = 0; i < frames; ++i) {
      frame(i, V);
      out.write(reinterpret_cast<const char*>(V.data()), static_cast<std::streamsize>(V.size() * sizeof(float)));
    }
  });
}

NpyArray readNpy(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(name, 0, "cannot open file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0)
    throw FileError(name, 0, "not a .npy file (no magic)");
  const int major = static_cast<unsigned char>(bytes[6]);
  std::size_t length = 0, start = 0;
  if (major == 1) {
    length = static_cast<unsigned char>(bytes[8]) | static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8;
    start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) throw FileError(name, 0, "truncated .npy header");
    for (int b = 0; b < 4; ++b) length |= static_cast<std::size_t>(static_cast<unsigned char>(bytes[8 + b])) << (8 * b);
    start = 12;
  } else {
    throw FileError(name, 0, ".npy format version " + std::to_string(major) + " is not supported");
  }
  if (bytes.size() < start + length) throw FileError(name, 0, "truncated .npy header");
  const std::string dict = bytes.substr(start, length);
  auto value = [&](const std::string& key) {
    const std::size_t k = dict.find("'" + key + "'");
    if (k == std::string::npos) throw FileError(name, 0, ".npy header has no '" + key + "'");
    std::size_t v = dict.find(':', k);
    if (v == std::string::npos) throw FileError(name, 0, ".npy header: bad '" + key + "'");
    return dict.substr(v + 1);
  };
  const std::string descr = value("descr");
  const bool f8 = descr.find("'<f8'") != std::string::npos, f4 = descr.find("'<f4'") != std::string::npos;
  if (!f8 && !f4) throw FileError(name, 0, ".npy dtype is not little-endian float64 or float32");
  const std::string order = value("fortran_order");
  if (order.compare(order.find_first_not_of(' '), 5, "False") != 0)
    throw FileError(name, 0, ".npy array is in Fortran order; only C order is read");
  const std::string shapeText = value("shape");
  const std::size_t open = shapeText.find('('), close = shapeText.find(')');
  if (open == std::string::npos || close == std::string::npos) throw FileError(name, 0, ".npy header: bad shape");
  NpyArray array;
  std::size_t count = 1;
  std::string number;
  for (std::size_t i = open + 1; i <= close; ++i) {
    const char ch = shapeText[i];
    if (ch >= '0' && ch <= '9') {
      number += ch;
    } else if (ch == ',' || ch == ')') {
      if (!number.empty()) {
        array.shape.push_back(std::stoll(number));
        count *= static_cast<std::size_t>(array.shape.back());
        number.clear();
      }
    } else if (ch != ' ') {
      throw FileError(name, 0, ".npy header: bad shape");
    }
  }
  const std::size_t size = f8 ? 8 : 4;
  const std::size_t data = start + length;
  if (bytes.size() - data != count * size)
    throw FileError(name, 0,
                    ".npy data has " + std::to_string(bytes.size() - data) + " bytes, the shape needs " +
                        std::to_string(count * size));
  array.values.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    if (f8) {
      std::memcpy(&array.values[i], bytes.data() + data + 8 * i, 8);
    } else {
      float f;
      std::memcpy(&f, bytes.data() + data + 4 * i, 4);
      array.values[i] = f;
    }
  }
  return array;
}

}  // namespace skinning::io
