#include "harmonic_weight_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "skinning/geometry/sparse_cholesky.h"
#include "skinning/geometry/weight_problem.h"

namespace skinning::plugins {
namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

HarmonicWeightSolver::HarmonicWeightSolver(HarmonicOptions options) : options_(options) {
  if (options_.maxInfluences < 0) throw Error("harmonic weights: max-influences must be 0 (all) or positive");
}

Eigen::MatrixXd HarmonicWeightSolver::solve(const Character& character, const Eigen::VectorXi& handles,
                                            const ProgressCallback& progress) {
  const auto start = Clock::now();
  auto stage = [&](double fraction, const char* name) {
    if (progress && !progress(fraction, name)) throw Cancelled();
  };
  report_ = HarmonicReport{};
  HarmonicReport r;
  const Mesh& mesh = character.mesh;
  const Eigen::Index n = mesh.vertexCount();
  const int K = character.skeleton.boneCount();
  const std::string who = "harmonic weights";
  r.vertices = static_cast<int>(n);
  r.bones = K;

  // The domain (the surface, or tetrahedra with the bone samples), its
  // vertices split into fixed (handles), free (solved), and the vertices of
  // components without handles (decided afterwards), and the blocks of -L.
  stage(0.0, options_.domain.volume ? "tetrahedral mesh" : "Laplacian");
  const PolyharmonicProblem problem = polyharmonicProblem(character, handles, options_.domain, 1, who, progress);
  const HandleSplit& split = problem.split;
  const int freeCount = static_cast<int>(split.freeVertices.size());
  r.laplacianMs = problem.matrixMs;

  stage(0.3, "factorization");
  auto t = Clock::now();
  SparseCholesky cholesky;
  cholesky.factor(problem.Qff,
                  "harmonic weights: cotangent Laplacian of the " + std::to_string(freeCount) + " free vertices");
  r.factorMs = millisecondsSince(t);

  // Right-hand sides -A_fc W_c, with W_c the 0/1 indicator of each bone's handle.
  stage(0.7, "solve");
  t = Clock::now();
  Eigen::MatrixXd X = -timesFixedValues(problem.Qfc, split, K);
  // A bone without handle vertices has a zero right-hand side, so a zero
  // solution: solve only the others' columns.
  std::vector<int> solved;
  for (int k = 0; k < K && X.rows() > 0; ++k)
    if (X.col(k).cwiseAbs().maxCoeff() > 0) solved.push_back(k);
  if (X.rows() == 0) {
    // every vertex is a handle vertex: nothing to solve
  } else if (static_cast<int>(solved.size()) == K) {
    cholesky.solveInPlace(X);
  } else {
    Eigen::MatrixXd Y(X.rows(), static_cast<Eigen::Index>(solved.size()));
    for (std::size_t j = 0; j < solved.size(); ++j) Y.col(static_cast<Eigen::Index>(j)) = X.col(solved[j]);
    cholesky.solveInPlace(Y);
    X.setZero();
    for (std::size_t j = 0; j < solved.size(); ++j) X.col(solved[j]) = Y.col(static_cast<Eigen::Index>(j));
  }
  r.solveMs = millisecondsSince(t);

  if (!X.allFinite()) throw Error("harmonic weights: the solve produced non-finite weights");

  // Handle rows are exact (one-hot) and handle-less components copy other rows,
  // so only the solved rows can miss the partition of unity, leave [0, 1] or
  // have more than maxInfluences weights: check and fix those alone.
  stage(0.9, "assembling weights");
  r.unityErrorBeforeClamping = partitionOfUnityError(X);
  r.largestClampingViolation = clampAndRenormalize(X);
  keepLargestInfluences(X, options_.maxInfluences);
  r.unityErrorAfterClamping = partitionOfUnityError(X);
  Eigen::MatrixXd W = problem.surfaceWeights(X, K);
  r.handlelessComponents = static_cast<int>(split.handlelessComponents.size());
  r.handlelessVertices = split.handlelessVertexCount();
  const std::vector<int> counts = handleCounts(problem.domain.handles, K);
  for (int k = 0; k < K; ++k)
    if (counts[k] == 0) r.bonesWithoutHandles.push_back(k);
  problem.warn(K, who);

  stage(1.0, "done");

  r.freeVertices = freeCount;
  r.handleVertices = static_cast<int>(split.fixedBone.size());
  r.components = split.components;
  r.degenerateFaces = problem.domain.report.degenerateElements;
  r.domain = problem.domain.report;
  r.totalMs = millisecondsSince(start);
  report_ = std::move(r);
  return W;
}

Statistics HarmonicWeightSolver::statistics() const {
  const HarmonicReport& r = report_;
  Statistics statistics = {{"vertices", double(r.vertices)},
                           {"bones", double(r.bones)},
                           {"free vertices", double(r.freeVertices)},
                           {"handle vertices", double(r.handleVertices)},
                           {"bones without handles", double(r.bonesWithoutHandles.size())},
                           {"connected components", double(r.components)},
                           {"handle-less components", double(r.handlelessComponents)},
                           {"handle-less component vertices", double(r.handlelessVertices)},
                           {"degenerate faces", double(r.degenerateFaces)},
                           {"partition of unity error before clamping", r.unityErrorBeforeClamping},
                           {"largest clamping violation", r.largestClampingViolation},
                           {"partition of unity error after clamping", r.unityErrorAfterClamping},
                           {"laplacian ms", r.laplacianMs},
                           {"factor ms", r.factorMs},
                           {"solve ms", r.solveMs},
                           {"total ms", r.totalMs}};
  appendDomainStatistics(r.domain, statistics);
  return statistics;
}

WeightSolverInfo HarmonicWeightSolver::info() {
  WeightSolverInfo info;
  info.name = "harmonic";
  info.description = "Harmonic weights: cotangent Laplace equation with the handles as Dirichlet constraints";
  info.parameters = {ParameterSpec::integer(
      "max-influences", 0, 0, 64,
      "Keep only the N largest weights per vertex and renormalize (production skinning stores 4 to 8); "
      "0 keeps all")};
  for (ParameterSpec& spec : weightDomainParameters()) info.parameters.push_back(std::move(spec));
  info.create = [](const ParameterSet& p) {
    HarmonicOptions options;
    options.maxInfluences = static_cast<int>(p.integer("max-influences"));
    options.domain = weightDomainOptions(p);
    return std::make_unique<HarmonicWeightSolver>(options);
  };
  return info;
}

}  // namespace skinning::plugins
