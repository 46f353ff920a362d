#include "skinning/self_intersections.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <iterator>
#include <set>
#include <utility>
#include <vector>

namespace skinning {

std::vector<int> selfIntersectingFaceList(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int* skipped) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
  Mesh mesh;
  std::vector<Mesh::Vertex_index> vertices;
  vertices.reserve(static_cast<std::size_t>(V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    vertices.push_back(mesh.add_vertex(Kernel::Point_3(V(i, 0), V(i, 1), V(i, 2))));
  int left = 0;
  std::vector<int> row;  // the row of F of each face of the mesh
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (a == b || b == c || a == c) {
      ++left;
      continue;
    }
    const Mesh::Face_index face = mesh.add_face(vertices[a], vertices[b], vertices[c]);
    if (face == Mesh::null_face()) {
      ++left;
      continue;
    }
    row.resize(std::max(row.size(), static_cast<std::size_t>(face.idx()) + 1), -1);
    row[static_cast<std::size_t>(face.idx())] = static_cast<int>(f);
  }
  if (skipped) *skipped = left;
  std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(mesh, std::back_inserter(pairs));
  std::set<int> faces;
  for (const auto& [first, second] : pairs) {
    faces.insert(row[static_cast<std::size_t>(first.idx())]);
    faces.insert(row[static_cast<std::size_t>(second.idx())]);
  }
  return {faces.begin(), faces.end()};
}

int selfIntersectingFaces(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, int* skipped) {
  return static_cast<int>(selfIntersectingFaceList(V, F, skipped).size());
}

SelfIntersectionMeter::SelfIntersectionMeter(const Eigen::MatrixXd& rest, const Eigen::MatrixXi& F)
    : F_(F), rest_(selfIntersectingFaceList(rest, F)) {}

int SelfIntersectionMeter::operator()(const Eigen::MatrixXd& V) const {
  const std::vector<int> now = selfIntersectingFaceList(V, F_);
  std::vector<int> made;
  std::set_difference(now.begin(), now.end(), rest_.begin(), rest_.end(), std::back_inserter(made));
  return static_cast<int>(made.size());
}

}  // namespace skinning
