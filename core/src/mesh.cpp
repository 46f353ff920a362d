#include "skinning/mesh.h"

#include <numeric>
#include <vector>

#include <Eigen/Geometry>

namespace skinning {

Components connectedComponents(const Mesh& mesh) {
  const Eigen::Index n = mesh.vertexCount();
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (Eigen::Index f = 0; f < mesh.faceCount(); ++f)
    for (int c = 1; c < 3; ++c) {
      int a = find(mesh.F(f, 0)), b = find(mesh.F(f, c));
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  Components result;
  result.label.resize(n);
  std::vector<int> rootLabel(static_cast<std::size_t>(n), -1);
  for (Eigen::Index v = 0; v < n; ++v) {
    int r = find(static_cast<int>(v));
    if (rootLabel[r] < 0) rootLabel[r] = result.count++;
    result.label(v) = rootLabel[r];
  }
  return result;
}

Eigen::VectorXd doubleAreas(const Mesh& mesh) {
  Eigen::VectorXd A(mesh.faceCount());
  for (Eigen::Index f = 0; f < mesh.faceCount(); ++f) {
    Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    A(f) = (b - a).cross(c - a).norm();
  }
  return A;
}

double boundingBoxDiagonal(const Eigen::MatrixXd& V) {
  if (V.rows() == 0) return 0.0;
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

}  // namespace skinning
