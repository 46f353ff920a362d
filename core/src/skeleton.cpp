#include "skinning/skeleton.h"

#include <algorithm>

#include "skinning/error.h"

namespace skinning {

Skeleton::Skeleton(Eigen::MatrixXd heads, Eigen::MatrixXd tails, const Eigen::MatrixXi& edges,
                   const std::vector<std::string>& edgeLocations)
    : heads_(std::move(heads)), tails_(std::move(tails)) {
  const int K = static_cast<int>(heads_.rows());
  auto where = [&](Eigen::Index e) {
    return e < static_cast<Eigen::Index>(edgeLocations.size()) ? edgeLocations[e] + ": "
                                                               : "skeleton edge " + std::to_string(e) + ": ";
  };
  if (heads_.cols() != 3 || tails_.cols() != 3 || tails_.rows() != K)
    throw Error("skeleton: heads and tails must both be K x 3");
  if (K == 0) throw Error("skeleton has no bones");
  if (edges.size() > 0 && edges.cols() != 2) throw Error("skeleton: edges must be P x 2 (parent, child)");

  for (int b = 0; b < K; ++b) {
    if (!heads_.row(b).allFinite() || !tails_.row(b).allFinite())
      throw Error("skeleton: bone " + std::to_string(b) + " has a non-finite coordinate");
    if ((tails_.row(b) - heads_.row(b)).norm() == 0.0)
      throw Error("skeleton: bone " + std::to_string(b) + " has zero length (head equals tail)");
  }

  parent_ = Eigen::VectorXi::Constant(K, -1);
  std::vector<Eigen::Index> parentEdge(K, -1);  // the edge that gave each bone its parent
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    const int p = edges(e, 0), c = edges(e, 1);
    if (p < 0 || p >= K || c < 0 || c >= K)
      throw Error(where(e) + "edge (" + std::to_string(p) + ", " + std::to_string(c) + ") names a bone outside 0.." +
                  std::to_string(K - 1));
    if (p == c) throw Error(where(e) + "bone " + std::to_string(c) + " is its own parent");
    if (parent_(c) >= 0)
      throw Error(where(e) + "bone " + std::to_string(c) + " has two parents (" + std::to_string(parent_(c)) + " and " +
                  std::to_string(p) + ")");
    parent_(c) = p;
    parentEdge[c] = e;
  }

  // Topological order by repeatedly emitting children of emitted bones; bones
  // left over sit on a cycle.
  std::vector<std::vector<int>> children(K);
  for (int b = 0; b < K; ++b)
    if (parent_(b) < 0)
      roots_.push_back(b);
    else
      children[parent_(b)].push_back(b);
  order_ = roots_;
  for (std::size_t i = 0; i < order_.size(); ++i)
    for (int c : children[order_[i]]) order_.push_back(c);
  if (static_cast<int>(order_.size()) != K) {
    // Every unreached bone leads, through its parents, into a cycle: walk up from
    // the first one until a bone repeats, then name exactly the bones on the loop
    // and the edge that closes it.
    std::vector<bool> reached(K, false);
    for (int b : order_) reached[b] = true;
    int b = 0;
    while (reached[b]) ++b;
    std::vector<int> seen(K, 0);
    while (!seen[b]) {
      seen[b] = 1;
      b = parent_(b);
    }
    std::vector<int> loop;
    for (int c = b; loop.empty() || c != b; c = parent_(c)) loop.push_back(c);
    std::sort(loop.begin(), loop.end());
    std::string cycle;
    for (int c : loop) cycle += (cycle.empty() ? "" : ", ") + std::to_string(c);
    throw Error(where(parentEdge[loop.front()]) + "the bone hierarchy has a cycle through bones " + cycle);
  }
}

Eigen::MatrixXi Skeleton::edges() const {
  Eigen::MatrixXi E(boneCount() - static_cast<int>(roots_.size()), 2);
  int e = 0;
  for (int b = 0; b < boneCount(); ++b)
    if (parent_(b) >= 0) E.row(e++) << parent_(b), b;
  return E;
}

}  // namespace skinning
