#include "skinning/skin_import.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "skinning/error.h"
#include "skinning/mesh.h"

namespace skinning {

Skeleton skeletonFromJoints(const Eigen::MatrixXd& heads, const std::vector<Eigen::Vector3d>& axisY,
                            const std::vector<int>& jointNodes, const std::vector<int>& nodeParent,
                            const Eigen::MatrixXd& V, std::vector<int>* boneParentOut) {
  const int K = static_cast<int>(jointNodes.size());
  if (heads.rows() != K || static_cast<int>(axisY.size()) != K)
    throw Error(std::to_string(K) + " joints, " + std::to_string(heads.rows()) + " heads, " +
                std::to_string(axisY.size()) + " axes");
  std::vector<int> boneOf(nodeParent.size(), -1);
  for (int k = 0; k < K; ++k) {
    const int node = jointNodes[k];
    if (node < 0 || node >= static_cast<int>(nodeParent.size()))
      throw Error("joint " + std::to_string(k) + " names node " + std::to_string(node) + ", outside the hierarchy");
    if (boneOf[node] >= 0)
      throw Error("joints " + std::to_string(boneOf[node]) + " and " + std::to_string(k) + " are the same node");
    boneOf[node] = k;
  }
  std::vector<int> boneParent(K, -1);
  std::vector<std::vector<int>> children(K);
  for (int k = 0; k < K; ++k) {
    int n = nodeParent[jointNodes[k]];
    while (n >= 0 && boneOf[n] < 0) n = nodeParent[n];
    if (n >= 0) {
      boneParent[k] = boneOf[n];
      children[boneOf[n]].push_back(k);
    }
  }
  std::vector<int> order;  // parents first
  for (int k = 0; k < K; ++k)
    if (boneParent[k] < 0) order.push_back(k);
  for (std::size_t i = 0; i < order.size(); ++i)
    for (int c : children[order[i]]) order.push_back(c);

  const double diagonal = boundingBoxDiagonal(V);
  const double scale = diagonal > 0 ? diagonal : std::max(1.0, K ? heads.cwiseAbs().maxCoeff() : 1.0);
  const double samePlace = 1e-6 * scale;
  Eigen::MatrixXd tails(K, 3);
  std::vector<double> length(K, 0.0);
  for (int b : order) {
    const Eigen::RowVector3d head = heads.row(b);
    bool found = false;
    for (int c : children[b])
      if ((heads.row(c) - head).norm() > samePlace) {
        tails.row(b) = heads.row(c);
        found = true;
        break;
      }
    if (!found) {
      double along = boneParent[b] >= 0 ? 0.5 * length[boneParent[b]] : 0.1 * scale;
      if (!(along > samePlace)) along = 0.1 * scale;  // never a zero-length bone
      tails.row(b) = head + along * axisY[b].transpose();
    }
    length[b] = (tails.row(b) - head).norm();
  }
  Eigen::MatrixXi edges(K - static_cast<int>(std::count(boneParent.begin(), boneParent.end(), -1)), 2);
  int e = 0;
  for (int k = 0; k < K; ++k)
    if (boneParent[k] >= 0) edges.row(e++) << boneParent[k], k;
  if (boneParentOut) *boneParentOut = boneParent;
  return Skeleton(heads, tails, edges);
}

std::vector<std::string> SkinWeightReport::findings(Eigen::Index vertexCount) const {
  std::vector<std::string> out;
  if (renormalized > 0)
    out.push_back(std::to_string(renormalized) + " of " + std::to_string(vertexCount) +
                  " vertices have skin weights that do not sum to 1 (worst sum " + std::to_string(worstSum) +
                  "); renormalized");
  if (unweighted > 0)
    out.push_back(std::to_string(unweighted) + " of " + std::to_string(vertexCount) +
                  " vertices have no skin weight; each was bound to the bone whose head is nearest");
  return out;
}

SkinWeightReport normalizeSkinWeights(const Eigen::MatrixXd& V, const Eigen::MatrixXd& heads, Eigen::MatrixXd& W,
                                      double tolerance) {
  SkinWeightReport report;
  for (Eigen::Index i = 0; i < W.rows(); ++i) {
    const double sum = W.row(i).sum();
    if (!std::isfinite(sum))
      throw Error("the skin weights of vertex " + std::to_string(i) + " overflow (sum " + std::to_string(sum) + ")");
    if (!(sum > 1e-12)) {
      Eigen::Index nearest = 0;
      (heads.rowwise() - V.row(i)).rowwise().squaredNorm().minCoeff(&nearest);
      W.row(i).setZero();
      W(i, nearest) = 1.0;
      ++report.unweighted;
      continue;
    }
    if (std::abs(sum - 1.0) > tolerance) {
      ++report.renormalized;
      if (std::abs(sum - 1.0) > std::abs(report.worstSum - 1.0)) report.worstSum = sum;
    }
    W.row(i) /= sum;
  }
  return report;
}

bool sameBindMatrix(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  const double linear =
      std::max(a.topLeftCorner<3, 3>().cwiseAbs().maxCoeff(), b.topLeftCorner<3, 3>().cwiseAbs().maxCoeff());
  const double move = std::max(
      {linear, a.topRightCorner<3, 1>().cwiseAbs().maxCoeff(), b.topRightCorner<3, 1>().cwiseAbs().maxCoeff()});
  return (a.topLeftCorner<3, 3>() - b.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff() <= 1e-5 * linear &&
         (a.topRightCorner<3, 1>() - b.topRightCorner<3, 1>()).cwiseAbs().maxCoeff() <= 1e-5 * move;
}

std::string matrixText(const Eigen::Matrix4d& m) {
  std::string out = "[";
  char buffer[32];
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buffer, sizeof buffer, "%.9g", m(r, c));
      if (c > 0) out += ' ';
      out += buffer;
    }
    out += r == 3 ? "]" : "; ";
  }
  return out;
}

}  // namespace skinning
