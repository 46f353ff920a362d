#include "skinning/geometry/crease.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "skinning/error.h"

namespace skinning {

Eigen::VectorXd vertexCreaseAngles(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  if (F.rows() > 0 && F.cols() != 3)
    throw Error("vertexCreaseAngles: F must be #F x 3, got " + std::to_string(F.cols()) + " columns");
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()))
    throw Error("vertexCreaseAngles: a face index is outside [0, " + std::to_string(V.rows()) + ")");
  // Unit face normals (zero for degenerate triangles).
  Eigen::MatrixXd N(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double length = n.norm();
    N.row(f) = (length > 0 && std::isfinite(length)) ? Eigen::RowVector3d((n / length).transpose())
                                                     : Eigen::RowVector3d::Zero();
  }
  // Undirected edges with their faces, sorted so that the faces of an edge are adjacent.
  std::vector<std::array<int, 3>> edges;  // i < j, face
  edges.reserve(static_cast<std::size_t>(3 * F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = F(f, k), j = F(f, (k + 1) % 3);
      if (i != j) edges.push_back({std::min(i, j), std::max(i, j), static_cast<int>(f)});
    }
  std::sort(edges.begin(), edges.end());
  Eigen::VectorXd angle = Eigen::VectorXd::Zero(V.rows());
  for (std::size_t e = 0; e < edges.size();) {
    std::size_t end = e;
    while (end < edges.size() && edges[end][0] == edges[e][0] && edges[end][1] == edges[e][1]) ++end;
    if (end - e == 2) {
      const Eigen::Vector3d n0 = N.row(edges[e][2]), n1 = N.row(edges[e + 1][2]);
      double a = 0.0;
      if (n0.squaredNorm() > 0 && n1.squaredNorm() > 0) a = std::atan2(n0.cross(n1).norm(), n0.dot(n1));
      angle(edges[e][0]) = std::max(angle(edges[e][0]), a);
      angle(edges[e][1]) = std::max(angle(edges[e][1]), a);
    }
    e = end;
  }
  return angle;
}

}  // namespace skinning
