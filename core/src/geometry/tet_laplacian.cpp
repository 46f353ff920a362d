#include "skinning/geometry/tet_laplacian.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "skinning/error.h"

namespace skinning {
namespace {

void checkTets(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T, const char* who) {
  if (T.rows() > 0 && T.cols() != 4) throw Error(std::string(who) + ": tetrahedra need 4 columns");
  if (T.size() > 0 && (T.minCoeff() < 0 || T.maxCoeff() >= V.rows()))
    throw Error(std::string(who) + ": a tetrahedron's vertex index is outside [0, " + std::to_string(V.rows()) + ")");
}

// 6 x the signed volume of tetrahedron t, and whether it counts as degenerate.
bool isDegenerate(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T, Eigen::Index t, double& sixVolume) {
  const Eigen::Vector3d a = V.row(T(t, 0)), b = V.row(T(t, 1)), c = V.row(T(t, 2)), d = V.row(T(t, 3));
  sixVolume = (b - a).dot((c - a).cross(d - a));
  double longest = 0;
  const Eigen::Vector3d p[4] = {a, b, c, d};
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) longest = std::max(longest, (p[i] - p[j]).norm());
  return !std::isfinite(sixVolume) || !std::isfinite(longest) ||
         std::abs(sixVolume) <= 1e-12 * longest * longest * longest;
}

}  // namespace

Eigen::SparseMatrix<double> tetCotangentLaplacian(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T,
                                                  int* degenerateTets) {
  checkTets(V, T, "tetCotangentLaplacian");
  // The 6 edges (i, j) of a tetrahedron and, for each, the opposite edge (k, l).
  static constexpr int edges[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                      {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(T.rows()) * 24);
  int skipped = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    double sixVolume = 0;
    if (isDegenerate(V, T, t, sixVolume)) {
      ++skipped;
      continue;
    }
    for (const auto& e : edges) {
      const int i = T(t, e[0]), j = T(t, e[1]), k = T(t, e[2]), l = T(t, e[3]);
      // The faces at edge kl are (k, l, i) and (k, l, j). Their normals, taken
      // perpendicular to kl and pointing to i and to j, span the dihedral angle.
      const Eigen::Vector3d axis = (V.row(l) - V.row(k)).transpose();
      const double length = axis.norm();
      const Eigen::Vector3d u = axis / length;
      Eigen::Vector3d toI = (V.row(i) - V.row(k)).transpose(), toJ = (V.row(j) - V.row(k)).transpose();
      toI -= u * u.dot(toI);
      toJ -= u * u.dot(toJ);
      const double cosine = toI.dot(toJ), sine = toI.cross(toJ).norm();
      const double w = length * (cosine / sine) / 6.0;
      triplets.emplace_back(i, j, w);
      triplets.emplace_back(j, i, w);
      triplets.emplace_back(i, i, -w);
      triplets.emplace_back(j, j, -w);
    }
  }
  if (degenerateTets) *degenerateTets = skipped;
  Eigen::SparseMatrix<double> L(V.rows(), V.rows());
  L.setFromTriplets(triplets.begin(), triplets.end());
  return L;
}

Eigen::VectorXd lumpedVertexVolumes(const Eigen::MatrixXd& V, const Eigen::MatrixXi& T) {
  checkTets(V, T, "lumpedVertexVolumes");
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(V.rows());
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    double sixVolume = 0;
    if (isDegenerate(V, T, t, sixVolume)) continue;
    const double quarter = std::abs(sixVolume) / 24.0;
    for (int c = 0; c < 4; ++c) mass(T(t, c)) += quarter;
  }
  return mass;
}

}  // namespace skinning
