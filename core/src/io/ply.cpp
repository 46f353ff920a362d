#include "skinning/io/ply.h"

#include <cmath>

#include "skinning/error.h"
#include "skinning/io/output_file.h"
#include "text_output.h"

namespace skinning::io {

namespace {

bool isToken(const std::string& name) {
  if (name.empty()) return false;
  for (const char ch : name)
    if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_')) return false;
  return true;
}

void checkColumns(const char* function, const std::vector<VertexColumn>& columns, Eigen::Index rows) {
  for (const VertexColumn& c : columns)
    if (c.values.size() != rows)
      throw Error(std::string(function) + ": column '" + c.name + "' has " + std::to_string(c.values.size()) +
                  " values for " + std::to_string(rows) + " vertices");
}

void appendValue(std::string& text, double x) {
  if (std::isnan(x))
    text += "nan";
  else
    detail::appendNumber(text, x);
}

std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char ch : text) {
    if (ch == '"') quoted += '"';
    quoted += ch;
  }
  quoted += '"';
  return quoted;
}

// Comment lines must stay one line each.
std::string oneLine(std::string text) {
  for (char& ch : text)
    if (ch == '\n' || ch == '\r') ch = ' ';
  return text;
}

}  // namespace

void writePly(std::ostream& out, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
              const std::vector<VertexColumn>& columns, const std::vector<std::string>& comments) {
  if (V.cols() != 3 && V.rows() > 0)
    throw Error("writePly: V must be #V x 3, got " + std::to_string(V.cols()) + " columns");
  if (F.cols() != 3 && F.rows() > 0)
    throw Error("writePly: F must be #F x 3, got " + std::to_string(F.cols()) + " columns");
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()))
    throw Error("writePly: a face index lies outside [0, " + std::to_string(V.rows()) + ")");
  checkColumns("writePly", columns, V.rows());
  for (std::size_t a = 0; a < columns.size(); ++a) {
    const std::string& name = columns[a].name;
    if (!isToken(name) || name == "x" || name == "y" || name == "z")
      throw Error("writePly: property name '" + name + "' must be letters, digits and '_', not x, y or z");
    for (std::size_t b = 0; b < a; ++b)
      if (columns[b].name == name) throw Error("writePly: property name '" + name + "' is given twice");
  }
  std::string header = "ply\nformat ascii 1.0\n";
  for (const std::string& c : comments) {
    header += "comment ";
    header += oneLine(c);
    header += '\n';
  }
  header +=
      "element vertex " + std::to_string(V.rows()) + "\nproperty double x\nproperty double y\nproperty double z\n";
  for (const VertexColumn& c : columns) {
    header += "property double ";
    header += c.name;
    header += '\n';
  }
  header += "element face " + std::to_string(F.rows()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  out << header;
  detail::writeItems(out, V.rows(), [&](std::string& t, std::int64_t i) {
    for (int k = 0; k < 3; ++k) {
      if (k) t += ' ';
      appendValue(t, V(i, k));
    }
    for (const VertexColumn& c : columns) {
      t += ' ';
      appendValue(t, c.values(i));
    }
    t += '\n';
  });
  detail::writeItems(out, F.rows(), [&](std::string& t, std::int64_t f) {
    t += '3';
    for (int k = 0; k < 3; ++k) {
      t += ' ';
      detail::appendNumber(t, static_cast<long long>(F(f, k)));
    }
    t += '\n';
  });
}

void writePly(const std::filesystem::path& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
              const std::vector<VertexColumn>& columns, const std::vector<std::string>& comments) {
  writeFileAtomically(path, [&](std::ostream& out) { writePly(out, V, F, columns, comments); });
}

void writeVertexCsv(std::ostream& out, const std::vector<VertexColumn>& columns,
                    const std::vector<std::string>& comments) {
  const Eigen::Index rows = columns.empty() ? 0 : columns.front().values.size();
  checkColumns("writeVertexCsv", columns, rows);
  std::string header;
  for (const std::string& c : comments) {
    header += "# ";
    header += oneLine(c);
    header += '\n';
  }
  header += "vertex";
  for (const VertexColumn& c : columns) {
    header += ',';
    header += csvField(oneLine(c.name));
  }
  out << header << '\n';
  detail::writeItems(out, rows, [&](std::string& t, std::int64_t i) {
    detail::appendNumber(t, static_cast<long long>(i));
    for (const VertexColumn& c : columns) {
      t += ',';
      appendValue(t, c.values(i));
    }
    t += '\n';
  });
}

void writeVertexCsv(const std::filesystem::path& path, const std::vector<VertexColumn>& columns,
                    const std::vector<std::string>& comments) {
  writeFileAtomically(path, [&](std::ostream& out) { writeVertexCsv(out, columns, comments); });
}

}  // namespace skinning::io
