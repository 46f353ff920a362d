#include "skinning/io/obj.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <string>

#include "skinning/error.h"
#include "skinning/io/output_file.h"
#include "skinning/io/text_reader.h"
#include "skinning/parallel.h"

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

}  // namespace

ObjReadResult readObj(const std::filesystem::path& path) {
  TextReader reader(path);
  std::vector<double> coordinates;
  // Face statements, flat: the corners of statement s are corners[begin[s] .. begin[s + 1]).
  std::vector<int> corners, begin{0}, lines;
  // Upper bounds ("v 0 0 0" and "f 1 2 3" take 8 bytes at the least): reserved
  // address space costs nothing until it is written, and no array is copied.
  const std::size_t statements = reader.size() / 8 + 1;
  coordinates.reserve(3 * statements);
  corners.reserve(3 * statements);
  begin.reserve(statements + 1);
  lines.reserve(statements);
  while (reader.nextLine()) {
    const auto& t = reader.tokens();
    if (t.empty() || t[0][0] == '#') continue;
    if (t[0] == "v") {
      if (t.size() < 4) reader.fail("vertex needs 3 coordinates, found " + std::to_string(t.size() - 1));
      for (int c = 1; c <= 3; ++c) coordinates.push_back(reader.toDouble(t[c]));
    } else if (t[0] == "f") {
      if (t.size() < 4) reader.fail("face needs at least 3 vertices, found " + std::to_string(t.size() - 1));
      const long long defined = static_cast<long long>(coordinates.size() / 3);
      for (std::size_t i = 1; i < t.size(); ++i) corners.push_back(parseFaceIndex(reader, t[i], defined));
      begin.push_back(static_cast<int>(corners.size()));
      lines.push_back(reader.lineNumber());
    }
    // vt, vn, o, g, s, usemtl, mtllib, l, ... carry nothing we use.
  }

  ObjReadResult result;
  const Eigen::Index n = static_cast<Eigen::Index>(coordinates.size() / 3);
  result.mesh.V = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(coordinates.data(), n, 3);

  // Polygons as fans; faces that repeat a vertex are left out.
  std::vector<Eigen::Vector3i> candidates;
  std::vector<int> candidateLine;
  candidates.reserve(corners.size());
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
      auto fh = topology.add_face(topology.vertex_handle(t[0]), topology.vertex_handle(t[1]),
                                  topology.vertex_handle(t[2]));
      if (!fh.is_valid()) {
        result.rejectedFaces.push_back({candidateLine[f], "non-manifold (complex edge) or inconsistently oriented"});
        continue;
      }
      triangles.push_back(t);
    }
    std::stable_sort(result.rejectedFaces.begin(), result.rejectedFaces.end(),
                     [](const RejectedFace& x, const RejectedFace& y) { return x.line < y.line; });
  }
  result.mesh.F.resize(static_cast<Eigen::Index>(triangles.size()), 3);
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

namespace {

// Appends x in the shortest form that reads back to the same double
// (std::to_chars; locale-independent, no iostream per value).
inline void appendNumber(std::string& text, double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  text.append(buffer, result.ptr);
}

inline void appendNumber(std::string& text, long long x) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  text.append(buffer, result.ptr);
}

// The text of rows [begin, end) of one kind of statement, formatted in parallel
// chunks and written in order, so the file is the same for any thread count.
template <class Format>
void writeStatements(std::ostream& out, Eigen::Index count, const Format& format) {
  constexpr std::int64_t kChunk = 1 << 15;
  const std::int64_t chunks = chunkCount(count, kChunk);
  // Two chunks of text at a time per thread at most: 64 chunks in flight.
  for (std::int64_t c0 = 0; c0 < chunks; c0 += 64) {
    const std::int64_t c1 = std::min(chunks, c0 + 64);
    std::vector<std::string> text(static_cast<std::size_t>(c1 - c0));
    parallelFor(c1 - c0, 1, [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t c = b; c < e; ++c) {
        std::string& t = text[static_cast<std::size_t>(c)];
        const std::int64_t first = (c0 + c) * kChunk, last = std::min<std::int64_t>(count, first + kChunk);
        t.reserve(static_cast<std::size_t>(last - first) * 64);
        for (std::int64_t i = first; i < last; ++i) format(t, static_cast<Eigen::Index>(i));
      }
    });
    for (const std::string& t : text) out.write(t.data(), static_cast<std::streamsize>(t.size()));
  }
}

}  // namespace

void writeObj(std::ostream& out, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXi& edges) {
  writeStatements(out, V.rows(), [&](std::string& t, Eigen::Index i) {
    t += "v ";
    appendNumber(t, V(i, 0));
    t += ' ';
    appendNumber(t, V(i, 1));
    t += ' ';
    appendNumber(t, V(i, 2));
    t += '\n';
  });
  writeStatements(out, F.rows(), [&](std::string& t, Eigen::Index f) {
    t += "f ";
    appendNumber(t, static_cast<long long>(F(f, 0)) + 1);
    t += ' ';
    appendNumber(t, static_cast<long long>(F(f, 1)) + 1);
    t += ' ';
    appendNumber(t, static_cast<long long>(F(f, 2)) + 1);
    t += '\n';
  });
  writeStatements(out, edges.rows(), [&](std::string& t, Eigen::Index e) {
    t += "l ";
    appendNumber(t, static_cast<long long>(edges(e, 0)) + 1);
    t += ' ';
    appendNumber(t, static_cast<long long>(edges(e, 1)) + 1);
    t += '\n';
  });
}

void writeObj(const std::filesystem::path& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
              const Eigen::MatrixXi& edges) {
  writeFileAtomically(path, [&](std::ostream& out) { writeObj(out, V, F, edges); });
}

}  // namespace skinning::io
