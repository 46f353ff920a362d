#include "skinning/io/obj.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <cstdio>
#include <iomanip>

#include "skinning/error.h"
#include "skinning/io/output_file.h"
#include "skinning/io/text_reader.h"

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

struct FaceStatement {
  int line;
  std::vector<int> vertices;  // 0-based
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

}  // namespace

ObjReadResult readObj(const std::filesystem::path& path) {
  TextReader reader(path);
  std::vector<Eigen::Vector3d> positions;
  std::vector<FaceStatement> faces;
  while (reader.nextLine()) {
    const auto& t = reader.tokens();
    if (t.empty() || t[0][0] == '#') continue;
    if (t[0] == "v") {
      if (t.size() < 4) reader.fail("vertex needs 3 coordinates, found " + std::to_string(t.size() - 1));
      positions.emplace_back(reader.toDouble(t[1]), reader.toDouble(t[2]), reader.toDouble(t[3]));
    } else if (t[0] == "f") {
      if (t.size() < 4) reader.fail("face needs at least 3 vertices, found " + std::to_string(t.size() - 1));
      FaceStatement face{reader.lineNumber(), {}};
      for (std::size_t i = 1; i < t.size(); ++i)
        face.vertices.push_back(parseFaceIndex(reader, t[i], static_cast<long long>(positions.size())));
      faces.push_back(std::move(face));
    }
    // vt, vn, o, g, s, usemtl, mtllib, l, ... carry nothing we use.
  }

  ObjReadResult result;
  result.mesh.V.resize(static_cast<Eigen::Index>(positions.size()), 3);
  for (std::size_t i = 0; i < positions.size(); ++i) result.mesh.V.row(static_cast<Eigen::Index>(i)) = positions[i];

  QuietOpenMesh quiet;
  TriMesh topology;
  topology.reserve(positions.size(), 3 * faces.size(), 2 * faces.size());
  for (const auto& p : positions) topology.add_vertex(TriMesh::Point(p.x(), p.y(), p.z()));

  std::vector<Eigen::Vector3i> triangles;
  triangles.reserve(faces.size());
  for (const auto& face : faces) {
    for (std::size_t k = 1; k + 1 < face.vertices.size(); ++k) {
      const int a = face.vertices[0], b = face.vertices[k], c = face.vertices[k + 1];
      if (a == b || b == c || a == c) {
        result.rejectedFaces.push_back({face.line, "repeats a vertex"});
        continue;
      }
      auto fh = topology.add_face(topology.vertex_handle(a), topology.vertex_handle(b), topology.vertex_handle(c));
      if (!fh.is_valid()) {
        result.rejectedFaces.push_back({face.line, "non-manifold (complex edge) or inconsistently oriented"});
        continue;
      }
      triangles.emplace_back(a, b, c);
    }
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

void writeObj(std::ostream& out, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXi& edges) {
  out << std::setprecision(17);
  for (Eigen::Index i = 0; i < V.rows(); ++i) out << "v " << V(i, 0) << ' ' << V(i, 1) << ' ' << V(i, 2) << '\n';
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    out << "f " << F(f, 0) + 1 << ' ' << F(f, 1) + 1 << ' ' << F(f, 2) + 1 << '\n';
  for (Eigen::Index e = 0; e < edges.rows(); ++e) out << "l " << edges(e, 0) + 1 << ' ' << edges(e, 1) + 1 << '\n';
}

void writeObj(const std::filesystem::path& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
              const Eigen::MatrixXi& edges) {
  writeFileAtomically(path, [&](std::ostream& out) { writeObj(out, V, F, edges); });
}

}  // namespace skinning::io
