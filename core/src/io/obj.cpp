#include "skinning/io/obj.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "skinning/error.h"
#include "skinning/huge_pages.h"
#include "skinning/io/output_file.h"
#include "skinning/io/text_reader.h"
#include "skinning/parallel.h"
#include "text_output.h"

namespace skinning::io {
namespace {

struct DoubleTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

// Silences OpenMesh's "complex edge" messages while we add faces ourselves and
// report the failures with line numbers.
class QuietOpenMesh {
 public:
  QuietOpenMesh() : wasEnabled_(omerr().is_enabled()) { omerr().disable(); }
  ~QuietOpenMesh() {
    if (wasEnabled_) omerr().enable();
  }

 private:
  bool wasEnabled_;
};

int parseFaceIndex(const TextReader& reader, std::string_view token, long long vertexCount) {
  std::string_view first = token.substr(0, token.find('/'));
  if (first.empty()) reader.fail("face entry '" + std::string(token) + "' has no vertex index");
  long long index = reader.toInteger(first);
  if (index < 0) index = vertexCount + index + 1;  // relative index: -1 is the last vertex so far
  if (index < 1 || index > vertexCount)
    reader.fail("vertex index " + std::string(first) + " out of range (" + std::to_string(vertexCount) +
                " vertices defined so far)");
  return static_cast<int>(index - 1);
}

// True when the triangles form an oriented 2-manifold (with or without
// boundary): no directed edge is used twice, and the triangles around each
// vertex form one fan (a closed cycle or a single open chain). Then every face
// can be added to a half-edge mesh in any order, and the OpenMesh pass that
// finds the faces that cannot be added (and why) is not needed. O(#F), in
// parallel over the vertices.
bool isOrientedManifold(Eigen::Index vertexCount, const std::vector<Eigen::Vector3i>& triangles) {
  // Corners around each vertex: for corner (f, c) at v, the next vertex b and
  // the previous vertex a of the triangle (edges v -> b and a -> v).
  const std::size_t n = static_cast<std::size_t>(vertexCount);
  std::vector<int> start(n + 1, 0);
  for (const auto& t : triangles)
    for (int c = 0; c < 3; ++c) ++start[static_cast<std::size_t>(t[c]) + 1];
  for (std::size_t v = 0; v < n; ++v) start[v + 1] += start[v];
  std::vector<int> next(static_cast<std::size_t>(start[n])), prev(next.size());
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (const auto& t : triangles)
      for (int c = 0; c < 3; ++c) {
        const int at = fill[static_cast<std::size_t>(t[c])]++;
        next[at] = t[(c + 1) % 3];
        prev[at] = t[(c + 2) % 3];
      }
  }
  const long long bad = parallelSum(vertexCount, 1 << 14, 0LL, [&](std::int64_t b, std::int64_t e) {
    long long count = 0;
    for (std::int64_t v = b; v < e; ++v) {
      const int s = start[v], k = start[v + 1] - s;
      if (k == 0) continue;
      // Outgoing edges unique; a corner j follows corner i around v when
      // next[i] == prev[j]. One fan: at most one corner without a predecessor,
      // and the walk from it (or from any corner of a cycle) meets all k.
      int firstWithout = -1, without = 0;
      for (int i = 0; i < k; ++i) {
        bool hasPredecessor = false;
        for (int j = 0; j < k; ++j) {
          if (j != i && next[s + j] == next[s + i]) {
            ++count;  // directed edge used twice
            break;
          }
          if (next[s + j] == prev[s + i]) hasPredecessor = true;
        }
        if (!hasPredecessor) {
          ++without;
          firstWithout = i;
        }
      }
      if (without > 1) {
        ++count;
        continue;
      }
      int at = firstWithout >= 0 ? firstWithout : 0, visited = 1;
      for (; visited < k; ++visited) {
        int follower = -1;
        for (int j = 0; j < k; ++j)
          if (prev[s + j] == next[s + at]) follower = j;
        if (follower < 0 || follower == (firstWithout >= 0 ? firstWithout : 0)) break;
        at = follower;
      }
      if (visited != k) ++count;
    }
    return count;
  });
  return bad == 0;
}

// The statements of one piece of an OBJ file: coordinates (3 per `v`) and face
// corners, flat (the corners of statement s are corners[begin[s] .. begin[s+1]),
// begin[0] = 0), with each face's line.
struct Statements {
  std::vector<double> coordinates;
  std::vector<int> corners, begin{0}, lines;
};

// Parses `reader`'s lines; `vertexOffset`: the `v` statements before this piece
// (for the range check and relative indices).
void parseStatements(TextReader& reader, long long vertexOffset, Statements& out) {
  // Upper bounds ("v 0 0 0" and "f 1 2 3" take 8 bytes at the least): reserved
  // address space costs nothing until it is written, and no array is copied.
  const std::size_t statements = reader.remaining().size() / 8 + 1;
  reserveLarge(out.coordinates, 3 * statements);
  reserveLarge(out.corners, 3 * statements);
  reserveLarge(out.begin, statements + 1);
  reserveLarge(out.lines, statements);
  while (reader.nextLine()) {
    const auto& t = reader.tokens();
    if (t.empty() || t[0][0] == '#') continue;
    if (t[0] == "v") {
      if (t.size() < 4) reader.fail("vertex needs 3 coordinates, found " + std::to_string(t.size() - 1));
      for (int c = 1; c <= 3; ++c) out.coordinates.push_back(reader.toDouble(t[c]));
    } else if (t[0] == "f") {
      if (t.size() < 4) reader.fail("face needs at least 3 vertices, found " + std::to_string(t.size() - 1));
      const long long defined = vertexOffset + static_cast<long long>(out.coordinates.size() / 3);
      for (std::size_t i = 1; i < t.size(); ++i) out.corners.push_back(parseFaceIndex(reader, t[i], defined));
      out.begin.push_back(static_cast<int>(out.corners.size()));
      out.lines.push_back(reader.lineNumber());
    }
    // vt, vn, o, g, s, usemtl, mtllib, l, ... carry nothing we use.
  }
}

// Line breaks and `v` statements in `text` (which starts at a line start), by
// TextReader's rules: LF, CRLF or a lone CR end a line; a `v` statement's first
// token is exactly "v".
void countLines(std::string_view text, int& lines, long long& vertices) {
  lines = 0;
  vertices = 0;
  const char* t = text.data();
  const std::size_t n = text.size();
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; };
  for (std::size_t i = 0; i < n;) {
    ++lines;  // a line starts at i (as TextReader::nextLine counts them)
    std::size_t j = i;
    while (j < n && space(t[j])) ++j;
    if (j < n && t[j] == 'v' && (j + 1 == n || space(t[j + 1]) || t[j + 1] == '\r' || t[j + 1] == '\n')) ++vertices;
    while (j < n && t[j] != '\n' && t[j] != '\r') ++j;
    i = j + (j + 1 < n && t[j] == '\r' && t[j + 1] == '\n' ? 2 : 1);
  }
}

}  // namespace

ObjReadResult readObj(const std::filesystem::path& path) {
  TextReader reader(path);
  const std::string_view text = reader.remaining();
  // Large files are parsed in pieces in parallel, cut after a '\n' (so never
  // inside a CRLF); each piece learns its first line number and the vertices
  // defined before it from a counting pass, so messages and relative indices
  // are exactly those of a serial read, and the first error in the file wins.
  constexpr std::size_t kPiece = 8u << 20;
  std::vector<std::size_t> cuts{0};
  for (std::size_t at = kPiece; at < text.size(); at += kPiece) {
    const std::size_t nl = text.find('\n', std::max(at, cuts.back()));
    if (nl == std::string_view::npos) break;
    if (nl + 1 < text.size()) cuts.push_back(nl + 1);
    at = nl + 1;
  }
  cuts.push_back(text.size());
  const std::int64_t pieces = static_cast<std::int64_t>(cuts.size()) - 1;
  std::vector<Statements> parsed(static_cast<std::size_t>(pieces));
  if (pieces <= 1) {
    parseStatements(reader, 0, parsed[0]);
  } else {
    std::vector<int> lineCount(static_cast<std::size_t>(pieces));
    std::vector<long long> vertexCount(static_cast<std::size_t>(pieces));
    parallelFor(pieces, 1, [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t k = b; k < e; ++k)
        countLines(text.substr(cuts[k], cuts[k + 1] - cuts[k]), lineCount[k], vertexCount[k]);
    });
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(pieces));
    parallelFor(pieces, 1, [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t k = b; k < e; ++k) {
        int firstLine = 0;
        long long vertexOffset = 0;
        for (std::int64_t j = 0; j < k; ++j) {
          firstLine += lineCount[j];
          vertexOffset += vertexCount[j];
        }
        try {
          TextReader piece(reader.name(), text.substr(cuts[k], cuts[k + 1] - cuts[k]), firstLine);
          parseStatements(piece, vertexOffset, parsed[k]);
          if (static_cast<long long>(parsed[k].coordinates.size() / 3) != vertexCount[k])
            throw Error(reader.name() + ": internal error: vertex count of a piece disagrees with its parse");
        } catch (...) {
          errors[k] = std::current_exception();
        }
      }
    });
    for (const auto& error : errors)
      if (error) std::rethrow_exception(error);
  }
  // The pieces, concatenated in file order.
  Statements all;
  if (parsed.size() == 1) {
    all = std::move(parsed[0]);
  } else {
    std::size_t coordinates = 0, corners = 0, statements = 0;
    for (const Statements& p : parsed) {
      coordinates += p.coordinates.size();
      corners += p.corners.size();
      statements += p.lines.size();
    }
    reserveLarge(all.coordinates, coordinates);
    reserveLarge(all.corners, corners);
    reserveLarge(all.begin, statements + 1);
    reserveLarge(all.lines, statements);
  }
  for (std::size_t k = parsed.size() == 1 ? 1 : 0; k < parsed.size(); ++k) {
    Statements& p = parsed[k];
    all.coordinates.insert(all.coordinates.end(), p.coordinates.begin(), p.coordinates.end());
    const int base = static_cast<int>(all.corners.size());
    all.corners.insert(all.corners.end(), p.corners.begin(), p.corners.end());
    for (std::size_t s = 1; s < p.begin.size(); ++s) all.begin.push_back(base + p.begin[s]);
    all.lines.insert(all.lines.end(), p.lines.begin(), p.lines.end());
    p = Statements{};  // each piece's memory back as soon as it is copied
  }
  const std::vector<double>& coordinates = all.coordinates;
  const std::vector<int>& corners = all.corners;
  const std::vector<int>& begin = all.begin;
  const std::vector<int>& lines = all.lines;

  ObjReadResult result;
  const Eigen::Index n = static_cast<Eigen::Index>(coordinates.size() / 3);
  resizeLarge(result.mesh.V, n, 3);
  result.mesh.V = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(coordinates.data(), n, 3);

  // Polygons as fans; faces that repeat a vertex are left out.
  std::vector<Eigen::Vector3i> candidates;
  std::vector<int> candidateLine;
  reserveLarge(candidates, corners.size());
  for (std::size_t s = 0; s + 1 < begin.size(); ++s)
    for (int k = begin[s] + 1; k + 1 < begin[s + 1]; ++k) {
      const int a = corners[begin[s]], b = corners[k], c = corners[k + 1];
      if (a == b || b == c || a == c) {
        result.rejectedFaces.push_back({lines[s], "repeats a vertex"});
        continue;
      }
      candidates.emplace_back(a, b, c);
      candidateLine.push_back(lines[s]);
    }

  std::vector<Eigen::Vector3i> triangles;
  if (isOrientedManifold(n, candidates)) {
    triangles = std::move(candidates);
  } else {
    // Add the faces one by one to a half-edge mesh, in file order, as OpenMesh's
    // reader would, and report each one it refuses.
    QuietOpenMesh quiet;
    TriMesh topology;
    topology.reserve(static_cast<std::size_t>(n), 3 * candidates.size(), 2 * candidates.size());
    for (Eigen::Index i = 0; i < n; ++i)
      topology.add_vertex(TriMesh::Point(result.mesh.V(i, 0), result.mesh.V(i, 1), result.mesh.V(i, 2)));
    triangles.reserve(candidates.size());
    for (std::size_t f = 0; f < candidates.size(); ++f) {
      const auto& t = candidates[f];
      auto fh =
          topology.add_face(topology.vertex_handle(t[0]), topology.vertex_handle(t[1]), topology.vertex_handle(t[2]));
      if (!fh.is_valid()) {
        result.rejectedFaces.push_back({candidateLine[f], "non-manifold (complex edge) or inconsistently oriented"});
        continue;
      }
      triangles.push_back(t);
    }
    std::stable_sort(result.rejectedFaces.begin(), result.rejectedFaces.end(),
                     [](const RejectedFace& x, const RejectedFace& y) { return x.line < y.line; });
  }
  resizeLarge(result.mesh.F, static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t f = 0; f < triangles.size(); ++f) result.mesh.F.row(static_cast<Eigen::Index>(f)) = triangles[f];

  const Eigen::VectorXd areas = doubleAreas(result.mesh);
  const double scale = boundingBoxDiagonal(result.mesh.V);
  for (Eigen::Index f = 0; f < areas.size(); ++f)
    if (areas(f) <= 1e-14 * scale * scale) ++result.zeroAreaFaces;

  for (const auto& r : result.rejectedFaces)
    warn(path.string() + ":" + std::to_string(r.line) + ": face left out: " + r.reason);
  if (result.zeroAreaFaces > 0)
    warn(path.string() + ": " + std::to_string(result.zeroAreaFaces) + " faces have zero area");
  return result;
}

void writeObj(std::ostream& out, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXi& edges) {
  using detail::appendNumber;
  detail::writeItems(out, V.rows(), [&](std::string& t, std::int64_t i) {
    t += "v ";
    appendNumber(t, V(i, 0));
    t += ' ';
    appendNumber(t, V(i, 1));
    t += ' ';
    appendNumber(t, V(i, 2));
    t += '\n';
  });
  // "f a b c" and "l a b": the first `count` indices of each row, 1-based.
  auto indexLines = [&](const char* statement, const Eigen::MatrixXi& indices, int count) {
    detail::writeItems(out, indices.rows(), [&](std::string& t, std::int64_t r) {
      t += statement;
      for (int c = 0; c < count; ++c) {
        t += ' ';
        appendNumber(t, static_cast<long long>(indices(r, c)) + 1);
      }
      t += '\n';
    });
  };
  indexLines("f", F, 3);
  indexLines("l", edges, 2);
}

void writeObj(const std::filesystem::path& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
              const Eigen::MatrixXi& edges) {
  writeFileAtomically(path, [&](std::ostream& out) { writeObj(out, V, F, edges); });
}

}  // namespace skinning::io
