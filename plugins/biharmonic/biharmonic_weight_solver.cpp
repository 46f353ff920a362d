#include "biharmonic_weight_solver.h"

#include <chrono>
#include <string>

#include "skinning/geometry/sparse_cholesky.h"
#include "skinning/geometry/weight_problem.h"

namespace skinning::plugins {
namespace {

using Clock = std::chrono::steady_clock;
double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

BiharmonicWeightSolver::BiharmonicWeightSolver(BiharmonicOptions options) : options_(options) {
  if (options_.order < 1 || options_.order > 3) throw Error("biharmonic weights: order must be 1, 2 or 3");
  if (options_.maxInfluences < 0) throw Error("biharmonic weights: max-influences must be 0 (all) or positive");
}

Eigen::MatrixXd BiharmonicWeightSolver::solve(const Character& character, const Eigen::VectorXi& handles,
                                              const ProgressCallback& progress) {
  const auto start = Clock::now();
  auto stage = [&](double fraction, const char* name) {
    if (progress && !progress(fraction, name)) throw Cancelled();
  };
  report_ = BiharmonicReport{};
  BiharmonicReport r;
  const int K = character.skeleton.boneCount();
  const std::string who = "biharmonic weights";
  stage(0.0, options_.domain.volume ? "tetrahedral mesh" : "k-harmonic matrix");
  const PolyharmonicProblem problem =
      polyharmonicProblem(character, handles, options_.domain, options_.order, who, progress);
  const HandleSplit& split = problem.split;
  const Eigen::SparseMatrix<double>& Qff = problem.Qff;
  const Eigen::SparseMatrix<double>& Qfc = problem.Qfc;
  r.degenerateFaces = problem.domain.report.degenerateElements;
  r.matrixMs = problem.matrixMs;

  stage(0.3, "factorization");
  auto t = Clock::now();
  SparseCholesky cholesky;
  cholesky.factor(Qff, who + ": the order-" + std::to_string(options_.order) + " matrix of the " +
                           std::to_string(split.freeVertices.size()) + " free vertices");
  r.factorMs = millisecondsSince(t);

  stage(0.7, "solve");
  t = Clock::now();
  Eigen::MatrixXd X = -timesFixedValues(Qfc, split, K);
  cholesky.solveInPlace(X);
  r.solveMs = millisecondsSince(t);
  if (!X.allFinite()) throw Error(who + ": the solve produced non-finite weights");

  stage(0.9, "assembling weights");
  r.unityErrorBeforeClamping = partitionOfUnityError(X);
  r.negativeShare = X.size() ? double((X.array() < -1e-9).count()) / double(X.size()) : 0.0;
  r.largestViolation = clampAndRenormalize(X);
  keepLargestInfluences(X, options_.maxInfluences);
  Eigen::MatrixXd W = problem.surfaceWeights(X, K);
  problem.warn(K, who);
  stage(1.0, "done");

  r.freeVertices = static_cast<int>(split.freeVertices.size());
  r.handleVertices = static_cast<int>(split.fixedVertices.size());
  r.handlelessVertices = split.handlelessVertexCount();
  r.domain = problem.domain.report;
  r.totalMs = millisecondsSince(start);
  report_ = r;
  return W;
}

Statistics BiharmonicWeightSolver::statistics() const {
  const BiharmonicReport& r = report_;
  Statistics statistics = {{"order", double(options_.order)},
                           {"free vertices", double(r.freeVertices)},
                           {"handle vertices", double(r.handleVertices)},
                           {"handle-less component vertices", double(r.handlelessVertices)},
                           {"degenerate faces", double(r.degenerateFaces)},
                           {"partition of unity error before clamping", r.unityErrorBeforeClamping},
                           {"largest bound violation before clamping", r.largestViolation},
                           {"negative weight share", r.negativeShare},
                           {"matrix ms", r.matrixMs},
                           {"factor ms", r.factorMs},
                           {"solve ms", r.solveMs},
                           {"total ms", r.totalMs}};
  appendDomainStatistics(r.domain, statistics);
  return statistics;
}

WeightSolverInfo BiharmonicWeightSolver::info() {
  WeightSolverInfo info;
  info.name = "biharmonic";
  info.description =
      "Unconstrained k-harmonic weights (k = 2: biharmonic, L M^-1 L), Dirichlet at the handles; clamped to [0, 1]";
  info.parameters = {ParameterSpec::integer("order", 2, 1, 3, "k: 1 harmonic, 2 biharmonic, 3 triharmonic"),
                     ParameterSpec::integer("max-influences", 0, 0, 64,
                                            "Keep only the N largest weights per vertex and renormalize; 0 keeps all")};
  for (ParameterSpec& spec : weightDomainParameters()) info.parameters.push_back(std::move(spec));
  info.create = [](const ParameterSet& p) {
    BiharmonicOptions o;
    o.order = static_cast<int>(p.integer("order"));
    o.maxInfluences = static_cast<int>(p.integer("max-influences"));
    o.domain = weightDomainOptions(p);
    return std::make_unique<BiharmonicWeightSolver>(o);
  };
  return info;
}

}  // namespace skinning::plugins
