#include "bounded_biharmonic_weights.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/SparseCore>

#include "skinning/character.h"
#include "skinning/geometry/sparse_cholesky.h"
#include "skinning/geometry/weight_problem.h"

namespace skinning::plugins {
namespace {

using Clock = std::chrono::steady_clock;
using Sparse = Eigen::SparseMatrix<double>;
double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// sum_j 1/2 x_j^T Q x_j + b_j^T x_j, the energy over the free rows (constant
// handle-handle terms left out).
double energyOf(const Sparse& Q, const Eigen::MatrixXd& B, const Eigen::MatrixXd& X) {
  return 0.5 * (X.transpose() * (Q * X)).trace() + (B.transpose() * X).trace();
}

// The equality-constrained problem of one active set, solved exactly.
// active(i, j): pair fixed at 0. Returns X (#free x K), or throws Error.
class ActiveSetStep {
 public:
  ActiveSetStep(const Sparse& Q, const Eigen::MatrixXd& B) : Q_(Q), B_(B) {}

  Eigen::MatrixXd solve(const std::vector<char>& active, const Eigen::MatrixXd& previous, int& unknowns, int& freePairs,
                        double& factorMs) {
    const Eigen::Index n = Q_.rows(), K = B_.cols();
    // Per vertex its free bones; the pivot is the one with the largest previous weight.
    pivot_.assign(static_cast<std::size_t>(n), -1);
    unknown_.assign(static_cast<std::size_t>(n * K), -1);
    unknownsOf_.assign(static_cast<std::size_t>(n), {});
    int r = 0;
    freePairs = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      int best = -1;
      for (Eigen::Index j = 0; j < K; ++j)
        if (!active[i * K + j] && (best < 0 || previous(i, j) > previous(i, best))) best = static_cast<int>(j);
      if (best < 0) throw Error("bbw: internal error: vertex without a free bone");
      pivot_[i] = best;
      for (Eigen::Index j = 0; j < K; ++j)
        if (!active[i * K + j]) {
          ++freePairs;
          if (j != best) {
            unknown_[i * K + j] = r;
            unknownsOf_[i].push_back(r++);
          }
        }
    }
    unknowns = r;
    // x(i, j) = y_u for an unknown, 1 - sum of the vertex's unknowns for the
    // pivot, 0 when active. A = Z^T H Z and the right-hand side -Z^T (H x0 + b),
    // assembled from Q's entries bone by bone.
    Eigen::MatrixXd X0 = Eigen::MatrixXd::Zero(n, K);
    for (Eigen::Index i = 0; i < n; ++i) X0(i, pivot_[i]) = 1.0;
    const Eigen::MatrixXd R = Q_ * X0 + B_;  // gradient at x0
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(static_cast<std::size_t>(Q_.nonZeros()) * 4);
    for (Eigen::Index c = 0; c < Q_.outerSize(); ++c)
      for (Sparse::InnerIterator it(Q_, c); it; ++it) {
        const Eigen::Index a = it.row(), b = it.col();
        const double q = it.value();
        for (Eigen::Index j = 0; j < K; ++j) {
          const bool aFree = !active[a * K + j], bFree = !active[b * K + j];
          if (!aFree || !bFree) continue;
          const int ua = unknown_[a * K + j], ub = unknown_[b * K + j];
          // Coefficient lists: unknown -> {(u, +1)}, pivot -> {(v, -1) for the vertex's unknowns}.
          if (ua >= 0 && ub >= 0) {
            triplets.emplace_back(ua, ub, q);
          } else if (ua >= 0) {
            for (int v : unknownsOf_[b]) triplets.emplace_back(ua, v, -q);
          } else if (ub >= 0) {
            for (int v : unknownsOf_[a]) triplets.emplace_back(v, ub, -q);
          } else {
            for (int u : unknownsOf_[a])
              for (int v : unknownsOf_[b]) triplets.emplace_back(u, v, q);
          }
        }
      }
    Eigen::VectorXd y = Eigen::VectorXd::Zero(r);
    if (r > 0) {
      Sparse A(r, r);
      A.setFromTriplets(triplets.begin(), triplets.end());
      Eigen::MatrixXd rhs(r, 1);
      for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < K; ++j)
          if (const int u = unknown_[i * K + j]; u >= 0) rhs(u, 0) = -(R(i, j) - R(i, pivot_[i]));
      const auto t = Clock::now();
      SparseCholesky cholesky;
      cholesky.factor(A, "bbw: the active set system of " + std::to_string(r) + " unknowns");
      cholesky.solveInPlace(rhs);
      factorMs += millisecondsSince(t);
      y = rhs.col(0);
    }
    Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, K);
    for (Eigen::Index i = 0; i < n; ++i) {
      double rest = 1.0;
      for (Eigen::Index j = 0; j < K; ++j)
        if (const int u = unknown_[i * K + j]; u >= 0) {
          X(i, j) = y(u);
          rest -= y(u);
        }
      X(i, pivot_[i]) = rest;
    }
    return X;
  }

  int pivot(Eigen::Index i) const { return pivot_[static_cast<std::size_t>(i)]; }

 private:
  const Sparse& Q_;
  const Eigen::MatrixXd& B_;
  std::vector<int> pivot_, unknown_;
  std::vector<std::vector<int>> unknownsOf_;
};

// One bone alone, libigl's problem: min 1/2 x^T Q x + b^T x subject to
// 0 <= x <= 1, by the same primal-dual active set strategy (pairs at 0 or at 1;
// each iteration factors Q on the free vertices). x: the start on input, the
// solution on output. Returns the iterations; `converged` says whether the sets
// settled.
int boundedBone(const Sparse& Q, const Eigen::VectorXd& b, Eigen::VectorXd& x, int maxIterations, double tolerance,
                bool& converged, double& factorMs) {
  const Eigen::Index n = Q.rows();
  // state: 0 free, 1 at the lower bound, 2 at the upper bound
  std::vector<char> state(static_cast<std::size_t>(n), 0);
  for (Eigen::Index i = 0; i < n; ++i) state[i] = x(i) <= 0 ? 1 : (x(i) >= 1 ? 2 : 0);
  Eigen::VectorXi index(n);
  converged = false;
  int iteration = 1;
  for (; iteration <= maxIterations; ++iteration) {
    int m = 0;
    for (Eigen::Index i = 0; i < n; ++i) index(i) = state[i] == 0 ? m++ : -1;
    // Q_II x_I = -b_I - Q_IU 1, x_L = 0, x_U = 1.
    Eigen::VectorXd rhs = -b;
    Eigen::VectorXd fixed = Eigen::VectorXd::Zero(n);
    for (Eigen::Index i = 0; i < n; ++i)
      if (state[i] == 2) fixed(i) = 1.0;
    rhs -= Q * fixed;
    std::vector<Eigen::Triplet<double>> triplets;
    for (Eigen::Index c = 0; c < Q.outerSize(); ++c)
      if (index(c) >= 0)
        for (Sparse::InnerIterator it(Q, c); it; ++it)
          if (index(it.row()) >= 0) triplets.emplace_back(index(it.row()), index(c), it.value());
    Eigen::MatrixXd y(m, 1);
    for (Eigen::Index i = 0; i < n; ++i)
      if (index(i) >= 0) y(index(i), 0) = rhs(i);
    if (m > 0) {
      Sparse A(m, m);
      A.setFromTriplets(triplets.begin(), triplets.end());
      const auto t = Clock::now();
      SparseCholesky cholesky;
      cholesky.factor(A, "bbw: the bounded system of one bone (" + std::to_string(m) + " free vertices)");
      cholesky.solveInPlace(y);
      factorMs += millisecondsSince(t);
    }
    for (Eigen::Index i = 0; i < n; ++i) x(i) = index(i) >= 0 ? y(index(i), 0) : fixed(i);
    const Eigen::VectorXd g = Q * x + b;
    const double scale = std::max(g.cwiseAbs().maxCoeff(), 1e-300);
    int changes = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      char next = state[i];
      if (state[i] == 0)
        next = x(i) < -tolerance ? 1 : (x(i) > 1 + tolerance ? 2 : 0);
      else if (state[i] == 1 && g(i) < -tolerance * scale)
        next = 0;  // the energy falls if x_i grows
      else if (state[i] == 2 && g(i) > tolerance * scale)
        next = 0;  // ... if it shrinks
      changes += next != state[i];
      state[i] = next;
    }
    if (changes == 0) {
      converged = true;
      break;
    }
  }
  return std::min(iteration, maxIterations);
}

}  // namespace

BoundedBiharmonicWeights::BoundedBiharmonicWeights(BoundedBiharmonicOptions options) : options_(options) {
  if (options_.order < 1 || options_.order > 3) throw Error("bbw: order must be 1, 2 or 3");
  if (options_.maxIterations < 1) throw Error("bbw: max-iterations must be at least 1");
  if (!(options_.startThreshold >= 0) || options_.startThreshold >= 1)
    throw Error("bbw: start-threshold must be in [0, 1)");
  if (options_.maxInfluences < 0) throw Error("bbw: max-influences must be 0 (all) or positive");
}

Eigen::MatrixXd BoundedBiharmonicWeights::solve(const Character& character, const Eigen::VectorXi& handles,
                                                const ProgressCallback& progress) {
  const auto start = Clock::now();
  auto stage = [&](double fraction, const std::string& name) {
    if (progress && !progress(fraction, name)) throw Cancelled();
  };
  report_ = BoundedBiharmonicReport{};
  BoundedBiharmonicReport r;
  const int K = character.skeleton.boneCount();
  stage(0.0, options_.domain.volume ? "tetrahedral mesh" : "k-harmonic matrix");
  const PolyharmonicProblem problem =
      polyharmonicProblem(character, handles, options_.domain, options_.order, "bbw", progress);
  const HandleSplit& split = problem.split;
  const auto n = static_cast<Eigen::Index>(split.freeVertices.size());
  const Sparse& Q = problem.Qff;
  const Sparse& Qfc = problem.Qfc;
  const Eigen::MatrixXd B = timesFixedValues(Qfc, split, K);  // linear terms of the handles

  // The unconstrained minimizer: the start.
  stage(0.1, "unconstrained solve");
  auto t = Clock::now();
  Eigen::MatrixXd X;
  {
    SparseCholesky cholesky;
    cholesky.factor(Q, "bbw: the order-" + std::to_string(options_.order) + " matrix of the " + std::to_string(n) +
                           " free vertices");
    X = -B;
    cholesky.solveInPlace(X);
  }
  r.factorMs += millisecondsSince(t);
  if (!X.allFinite()) throw Error("bbw: the unconstrained solve produced non-finite weights");
  r.unconstrainedEnergy = energyOf(Q, B, X);

  // Each bone alone within [0, 1] (libigl's problem), from the unconstrained
  // solution: the weights of `partition-of-unity=normalize` once their rows
  // are rescaled, and the start of the coupled problem, which is then only a
  // few active set iterations away. Bones without handles stay at 0 (as
  // harmonic weights give them).
  const std::vector<int> counts = handleCounts(problem.domain.handles, K);
  const double boundTolerance = 1e-10;
  for (int j = 0; j < K; ++j) {
    stage(0.1 + 0.3 * j / K, "bone " + std::to_string(j) + " within the bounds");
    if (counts[j] == 0) {
      X.col(j).setZero();
      continue;
    }
    Eigen::VectorXd x = X.col(j);
    bool converged = false;
    r.boneIterations = std::max(
        r.boneIterations, boundedBone(Q, B.col(j), x, options_.maxIterations, boundTolerance, converged, r.factorMs));
    if (!converged) ++r.bonesNotConverged;
    X.col(j) = x;
  }
  if (!options_.coupled) {
    // libigl's normalization: each row rescaled to sum 1.
    r.converged = r.bonesNotConverged == 0;
    r.iterations = r.boneIterations;
  }
  std::vector<char> active(static_cast<std::size_t>(n * K), 0);
  for (Eigen::Index i = 0; options_.coupled && i < n; ++i) {
    Eigen::Index strongest = 0;
    for (Eigen::Index j = 0; j < K; ++j) {
      active[i * K + j] = counts[j] == 0 || X(i, j) <= options_.startThreshold;
      if (counts[j] > 0 && (counts[strongest] == 0 || X(i, j) > X(i, strongest))) strongest = j;
    }
    active[i * K + strongest] = 0;  // every vertex keeps a free bone
  }

  ActiveSetStep step(Q, B);
  // KKT to these tolerances ends the iteration: a weight above -1e-10 counts as
  // at its bound and is clamped at the end (the contract's 1e-8 with room to
  // spare); a multiplier above -1e-10 of the gradient's scale as non-negative.
  // The pairs left are degenerate (weight and multiplier both ~0), where
  // exact PDAS spends its last third of iterations without changing W.
  for (r.iterations = 1; options_.coupled && r.iterations <= options_.maxIterations; ++r.iterations) {
    stage(0.4 + 0.55 * (r.iterations - 1) / options_.maxIterations,
          "active set iteration " + std::to_string(r.iterations));
    X = step.solve(active, X, r.unknowns, r.freePairs, r.factorMs);
    if (!X.allFinite()) throw Error("bbw: an active set solve produced non-finite weights");
    // Multipliers of the active pairs from the gradient, relative to its scale.
    const Eigen::MatrixXd G = Q * X + B;
    const double scale = std::max(G.cwiseAbs().maxCoeff(), 1e-300);
    const double multiplierTolerance = 1e-10 * scale;
    int changes = 0;
    r.smallestMultiplier = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const int p = step.pivot(i);
      int freeLeft = 0;
      for (Eigen::Index j = 0; j < K; ++j) {
        char& a = active[i * K + j];
        if (counts[j] == 0) continue;
        if (a) {
          const double lambda = G(i, j) - G(i, p);
          r.smallestMultiplier = std::min(r.smallestMultiplier, lambda / scale);
          if (lambda < -multiplierTolerance) a = 0, ++changes;  // the energy falls if w_ij grows: release it
        } else if (X(i, j) < -boundTolerance) {
          a = 1, ++changes;  // below its bound: fix it at 0
        }
        freeLeft += !a;
      }
      if (freeLeft == 0) {  // all of a vertex's bones pushed to 0: keep the one whose multiplier is smallest
        Eigen::Index keep = -1;
        for (Eigen::Index j = 0; j < K; ++j)
          if (counts[j] > 0 && (keep < 0 || G(i, j) < G(i, keep))) keep = j;
        active[i * K + keep] = 0;
      }
    }
    r.lastChanges = changes;
    if (changes == 0) {
      r.converged = true;
      break;
    }
  }
  if (options_.coupled) r.iterations = std::min(r.iterations, options_.maxIterations);
  if (!r.converged)
    warn("bbw: the active set did not settle in " + std::to_string(options_.maxIterations) + " iterations (" +
         (options_.coupled ? std::to_string(r.lastChanges) + " pairs still changing"
                           : std::to_string(r.bonesNotConverged) + " bones") +
         "); the last iterate is clamped to the bounds");

  stage(0.95, "assembling weights");
  r.energy = energyOf(Q, B, X);
  r.unityError = partitionOfUnityError(X);
  r.largestViolation = clampAndRenormalize(X);
  keepLargestInfluences(X, options_.maxInfluences);
  Eigen::MatrixXd W = problem.surfaceWeights(X, K);
  problem.warn(K, "bbw");
  stage(1.0, "done");
  r.domain = problem.domain.report;
  r.totalMs = millisecondsSince(start);
  report_ = r;
  return W;
}

Statistics BoundedBiharmonicWeights::statistics() const {
  const BoundedBiharmonicReport& r = report_;
  Statistics statistics = {{"iterations", double(r.iterations)},
                           {"converged", r.converged ? 1.0 : 0.0},
                           {"active set changes in the last iteration", double(r.lastChanges)},
                           {"free pairs", double(r.freePairs)},
                           {"unknowns", double(r.unknowns)},
                           {"largest bound violation", r.largestViolation},
                           {"partition of unity error", r.unityError},
                           {"smallest relative multiplier", r.smallestMultiplier},
                           {"largest iterations of one bone alone", double(r.boneIterations)},
                           {"energy", r.energy},
                           {"unconstrained energy", r.unconstrainedEnergy},
                           {"factor ms", r.factorMs},
                           {"total ms", r.totalMs}};
  appendDomainStatistics(r.domain, statistics);
  return statistics;
}

WeightSolverInfo BoundedBiharmonicWeights::info() {
  WeightSolverInfo info;
  info.name = "bbw";
  info.description =
      "Bounded biharmonic weights (Jacobson et al. 2011): k-harmonic energy with bounds and partition of unity as "
      "constraints, solved exactly by a primal-dual active set method";
  info.parameters = {
      ParameterSpec::choice("partition-of-unity", "constraint", {"constraint", "normalize"},
                            "constraint: the paper's QP, all bones coupled (exact); normalize: each bone within [0, 1] "
                            "alone, rows rescaled afterwards (libigl's igl::bbw, faster)"),
      ParameterSpec::integer("order", 2, 1, 3, "k of the energy: 1 harmonic, 2 biharmonic (the paper), 3 triharmonic"),
      ParameterSpec::integer("max-iterations", 60, 1, 1000, "Active set iterations before the last iterate is used"),
      ParameterSpec::number("start-threshold", 1e-3, 0.0, 0.5,
                            "Initial active set: the unconstrained weights below this value start at 0"),
      ParameterSpec::integer("max-influences", 0, 0, 64,
                             "Keep only the N largest weights per vertex and renormalize; 0 keeps all")};
  for (ParameterSpec& spec : weightDomainParameters()) info.parameters.push_back(std::move(spec));
  info.create = [](const ParameterSet& p) {
    BoundedBiharmonicOptions o;
    o.coupled = p.text("partition-of-unity") == "constraint";
    o.order = static_cast<int>(p.integer("order"));
    o.maxIterations = static_cast<int>(p.integer("max-iterations"));
    o.startThreshold = p.number("start-threshold");
    o.maxInfluences = static_cast<int>(p.integer("max-influences"));
    o.domain = weightDomainOptions(p);
    return std::make_unique<BoundedBiharmonicWeights>(o);
  };
  return info;
}

}  // namespace skinning::plugins
