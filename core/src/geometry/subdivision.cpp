#include "skinning/geometry/subdivision.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "skinning/error.h"
#include "skinning/parallel.h"

namespace skinning {

Subdivision subdivideMidpoint(const Mesh& mesh) {
  const Eigen::Index n = mesh.vertexCount(), m = mesh.faceCount();
  if (m > 0 && (mesh.F.cols() != 3 || mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= n))
    throw Error("subdivision: faces must be #F x 3 with indices in [0, " + std::to_string(n) + ")");
  // Every corner's edge as a key (smaller << 32 | larger), sorted: the edges in
  // order, each corner finding its edge by binary search.
  auto key = [](int a, int b) {
    const auto lo = static_cast<std::uint64_t>(std::min(a, b)), hi = static_cast<std::uint64_t>(std::max(a, b));
    return lo << 32 | hi;
  };
  std::vector<std::uint64_t> keys(3 * static_cast<std::size_t>(m));
  for (Eigen::Index f = 0; f < m; ++f)
    for (int c = 0; c < 3; ++c) keys[3 * f + c] = key(mesh.F(f, c), mesh.F(f, (c + 1) % 3));
  std::vector<std::uint64_t> edges = keys;
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());

  Subdivision out;
  const Eigen::Index E = static_cast<Eigen::Index>(edges.size());
  out.edges.resize(E, 2);
  for (Eigen::Index e = 0; e < E; ++e) {
    out.edges(e, 0) = static_cast<int>(edges[e] >> 32);
    out.edges(e, 1) = static_cast<int>(edges[e] & 0xffffffffu);
  }
  out.mesh.V = interpolateAtMidpoints(mesh.V, out.edges);
  out.mesh.F.resize(4 * m, 3);
  parallelFor(m, kVertexGrain, [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t f = begin; f < end; ++f) {
      int mid[3];  // mid[c]: the midpoint of edge (c, c + 1)
      for (int c = 0; c < 3; ++c)
        mid[c] = static_cast<int>(n + (std::lower_bound(edges.begin(), edges.end(), keys[3 * f + c]) - edges.begin()));
      const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
      const int ab = mid[0], bc = mid[1], ca = mid[2];
      out.mesh.F.row(4 * f) << a, ab, ca;
      out.mesh.F.row(4 * f + 1) << ab, b, bc;
      out.mesh.F.row(4 * f + 2) << ca, bc, c;
      out.mesh.F.row(4 * f + 3) << ab, bc, ca;
    }
  });
  return out;
}

Eigen::MatrixXd interpolateAtMidpoints(const Eigen::MatrixXd& perVertex, const Eigen::MatrixXi& edges) {
  const Eigen::Index n = perVertex.rows(), E = edges.rows();
  if (E > 0 && (edges.cols() != 2 || edges.minCoeff() < 0 || edges.maxCoeff() >= n))
    throw Error("subdivision: edge endpoints must lie in [0, " + std::to_string(n) + ")");
  Eigen::MatrixXd out(n + E, perVertex.cols());
  out.topRows(n) = perVertex;
  parallelFor(E, kVertexGrain, [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t e = begin; e < end; ++e)
      out.row(n + e) = 0.5 * (perVertex.row(edges(e, 0)) + perVertex.row(edges(e, 1)));
  });
  return out;
}

Eigen::VectorXi handlesAtMidpoints(const Eigen::VectorXi& handles, const Eigen::MatrixXi& edges) {
  const Eigen::Index n = handles.size(), E = edges.rows();
  if (E > 0 && (edges.minCoeff() < 0 || edges.maxCoeff() >= n))
    throw Error("subdivision: edge endpoints must lie in [0, " + std::to_string(n) + ")");
  Eigen::VectorXi out(n + E);
  out.head(n) = handles;
  for (Eigen::Index e = 0; e < E; ++e) {
    const int a = handles(edges(e, 0)), b = handles(edges(e, 1));
    out(n + e) = a == b ? a : -1;
  }
  return out;
}

Character subdivideCharacter(const Character& character, int levels, Eigen::VectorXi* handles) {
  if (levels < 0) throw Error("subdivision: levels must be >= 0, got " + std::to_string(levels));
  if (handles && handles->size() != character.mesh.vertexCount())
    throw Error("subdivision: " + std::to_string(handles->size()) + " handles for " +
                std::to_string(character.mesh.vertexCount()) + " vertices");
  Character out = character;
  for (int level = 0; level < levels; ++level) {
    Subdivision s = subdivideMidpoint(out.mesh);
    for (ExamplePose& example : out.examples) example.V = interpolateAtMidpoints(example.V, s.edges);
    if (out.weights) out.weights = interpolateAtMidpoints(*out.weights, s.edges);
    if (handles) *handles = handlesAtMidpoints(*handles, s.edges);
    out.mesh = std::move(s.mesh);
  }
  return out;
}

}  // namespace skinning
