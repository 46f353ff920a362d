#include "skinning/mesh.h"

#include <numeric>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "skinning/error.h"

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

Eigen::MatrixXd vertexNormals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::RowVector3d n = (b - a).cross(c - a).transpose();  // length = twice the area
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n;
  }
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    const double length = N.row(i).norm();
    if (length > 0) N.row(i) /= length;
  }
  return N;
}

double boundingBoxDiagonal(const Eigen::MatrixXd& V) {
  if (V.rows() == 0) return 0.0;
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

void roundPositions(const Eigen::MatrixXd& D, Eigen::Ref<PositionsF> V, const char* who) {
  if (D.cols() != 3 || V.rows() != D.rows())
    throw Error(std::string(who) + ": the float output is " + std::to_string(V.rows()) + " x 3, the positions " +
                std::to_string(D.rows()) + " x " + std::to_string(D.cols()) + " (it must be #V x 3 already)");
  V = D.cast<float>();
}

}  // namespace skinning
