#include "fitted_weight_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include <Eigen/QR>

#include "skinning/geometry/laplacian.h"
#include "skinning/parallel.h"
#include "skinning/reference_frames.h"

namespace skinning::plugins {

FitTarget fitTarget(const Character& c) {
  FitTarget target;
  if (!c.examples.empty()) {
    for (const ExamplePose& e : c.examples) {
      target.shapes.push_back(e.V);
      target.poses.push_back(forwardKinematics(c.skeleton, e.pose));
    }
    target.source = std::to_string(c.examples.size()) + " example shapes";
    return target;
  }
  const std::string who = c.directory.empty() ? std::string("the character") : c.directory.string();
  if (!c.weights || !c.animation)
    throw Error("fit: " + who + " has no example shapes (egJ.obj with egJ.dmat) and no reference frames to fit to: " +
                (!c.weights && !c.animation ? std::string("it has neither skin weights of its own nor an animation")
                 : !c.weights               ? std::string("it has no skin weights of its own (W.dmat or a file's skin)")
                                            : std::string("it has no animation")));
  if (c.weights->rows() != c.mesh.vertexCount() || c.weights->cols() != c.skeleton.boneCount())
    throw Error("fit: the own weights of " + who + " are " + std::to_string(c.weights->rows()) + " x " +
                std::to_string(c.weights->cols()) + ", expected " + std::to_string(c.mesh.vertexCount()) + " x " +
                std::to_string(c.skeleton.boneCount()));
  for (const PoseParameters& p : referencePoses(*c.animation)) {
    target.shapes.push_back(ownSkinning(c, p));
    target.poses.push_back(forwardKinematics(c.skeleton, p));
  }
  target.source = std::to_string(target.shapes.size()) + " reference frames of its own skin";
  return target;
}

double simplexObjective(const Eigen::MatrixXd& B, const Eigen::VectorXd& b, double lambda, const Eigen::VectorXd& prior,
                        const Eigen::VectorXd& w) {
  double f = (B * w - b).squaredNorm();
  if (lambda > 0) f += lambda * (w - prior).squaredNorm();
  return f;
}

namespace {

// The minimizer of ||B_P z - b||^2 + lambda ||z - prior_P||^2 subject to
// sum z = 1 over the columns P (no sign constraint): z_P[0] = 1 - sum of the
// others eliminates the equality, the rest is an unconstrained least-squares
// problem solved by column-pivoting QR.
Eigen::VectorXd solveOnSupport(const Eigen::MatrixXd& B, const Eigen::VectorXd& b, double lambda,
                               const Eigen::VectorXd& prior, const std::vector<int>& P) {
  const Eigen::Index p = static_cast<Eigen::Index>(P.size());
  if (p == 1) return Eigen::VectorXd::Ones(1);
  const Eigen::Index R = B.rows(), rows = R + (lambda > 0 ? p : 0);
  // Stacked matrix C_P = [B_P; sqrt(lambda) I] and right-hand side d = [b; sqrt(lambda) prior_P].
  auto column = [&](Eigen::Index q) {
    Eigen::VectorXd col = Eigen::VectorXd::Zero(rows);
    col.head(R) = B.col(P[static_cast<std::size_t>(q)]);
    if (lambda > 0) col(R + q) = std::sqrt(lambda);
    return col;
  };
  Eigen::VectorXd d = Eigen::VectorXd::Zero(rows);
  d.head(R) = b;
  if (lambda > 0)
    for (Eigen::Index q = 0; q < p; ++q) d(R + q) = std::sqrt(lambda) * prior(P[static_cast<std::size_t>(q)]);
  const Eigen::VectorXd first = column(0);
  Eigen::MatrixXd M(rows, p - 1);
  for (Eigen::Index q = 1; q < p; ++q) M.col(q - 1) = column(q) - first;
  const Eigen::VectorXd y = M.colPivHouseholderQr().solve(d - first);
  Eigen::VectorXd z(p);
  z(0) = 1.0 - y.sum();
  z.tail(p - 1) = y;
  return z;
}

}  // namespace

Eigen::VectorXd fitOnSimplex(const Eigen::MatrixXd& B, const Eigen::VectorXd& b, double lambda,
                             const Eigen::VectorXd& prior, const std::vector<int>& allowed) {
  const Eigen::Index K = B.cols();
  std::vector<int> candidates = allowed;
  if (candidates.empty()) {
    candidates.resize(static_cast<std::size_t>(K));
    std::iota(candidates.begin(), candidates.end(), 0);
  }
  // Start at the best vertex of the simplex (a single bone; ties: the lower index).
  Eigen::VectorXd w = Eigen::VectorXd::Zero(K);
  int best = candidates.front();
  double bestValue = INFINITY;
  for (int k : candidates) {
    w.setZero();
    w(k) = 1;
    const double f = simplexObjective(B, b, lambda, prior, w);
    if (f < bestValue) bestValue = f, best = k;
  }
  w.setZero();
  w(best) = 1;
  std::vector<int> P{best};
  std::vector<bool> inP(static_cast<std::size_t>(K), false);
  inP[static_cast<std::size_t>(best)] = true;
  // Gradient scale for the optimality test: the largest diagonal of B^T B + lambda I.
  double scale = lambda;
  for (int k : candidates) scale = std::max(scale, B.col(k).squaredNorm() + lambda);
  const double tolerance = 1e-12 * std::max(scale, 1e-300);
  const int maxIterations = 4 * static_cast<int>(candidates.size()) + 20;
  for (int iteration = 0; iteration < maxIterations; ++iteration) {
    // Half the gradient: B^T (B w - b) + lambda (w - prior).
    Eigen::VectorXd g = B.transpose() * (B * w - b);
    if (lambda > 0) g += lambda * (w - prior);
    double onSet = 0;
    for (int k : P) onSet += g(k);
    onSet /= static_cast<double>(P.size());
    // KKT: the multipliers g_k - onSet of the weights at zero must be >= 0.
    int entering = -1;
    double mostNegative = -tolerance;
    for (int k : candidates)
      if (!inP[static_cast<std::size_t>(k)] && g(k) - onSet < mostNegative) mostNegative = g(k) - onSet, entering = k;
    if (entering < 0) break;
    P.insert(std::upper_bound(P.begin(), P.end(), entering), entering);
    inP[static_cast<std::size_t>(entering)] = true;
    bool progressed = true;
    for (bool firstStep = true;; firstStep = false) {
      const Eigen::VectorXd z = solveOnSupport(B, b, lambda, prior, P);
      bool feasible = true;
      for (Eigen::Index q = 0; q < z.size(); ++q) feasible = feasible && z(q) > 0;
      if (feasible) {
        for (std::size_t q = 0; q < P.size(); ++q) w(P[q]) = z(static_cast<Eigen::Index>(q));
        break;
      }
      if (firstStep) {
        const auto at = std::find(P.begin(), P.end(), entering) - P.begin();
        if (!(z(at) > 0)) {  // rounding: the entering weight cannot grow; the current w is optimal
          P.erase(P.begin() + at);
          inP[static_cast<std::size_t>(entering)] = false;
          progressed = false;
          break;
        }
      }
      // Step from w towards z until the first weight reaches 0, and drop it
      // (and any other that the step brought to 0).
      double alpha = 1;
      std::size_t leaving = P.size();
      for (std::size_t q = 0; q < P.size(); ++q) {
        const double zq = z(static_cast<Eigen::Index>(q)), wq = w(P[q]);
        if (zq > 0) continue;
        const double ratio = wq / (wq - zq);
        if (leaving == P.size() || ratio < alpha) alpha = ratio, leaving = q;
      }
      for (std::size_t q = 0; q < P.size(); ++q) w(P[q]) += alpha * (z(static_cast<Eigen::Index>(q)) - w(P[q]));
      w(P[leaving]) = 0;
      std::vector<int> kept;
      for (int k : P) {
        if (w(k) > 0) {
          kept.push_back(k);
        } else {
          w(k) = 0;
          inP[static_cast<std::size_t>(k)] = false;
        }
      }
      P = kept;
    }
    if (!progressed) break;
  }
  return w;
}

Eigen::VectorXd fitWithInfluenceLimit(const Eigen::MatrixXd& B, const Eigen::VectorXd& b, double lambda,
                                      const Eigen::VectorXd& prior, int maxInfluences, Eigen::VectorXd* unrestricted) {
  const Eigen::VectorXd full = fitOnSimplex(B, b, lambda, prior);
  if (unrestricted) *unrestricted = full;
  const Eigen::Index nonZeros = (full.array() > 0).count();
  if (maxInfluences <= 0 || nonZeros <= maxInfluences) return full;
  std::vector<int> order(static_cast<std::size_t>(full.size()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int c) { return full(a) > full(c); });
  std::vector<int> support(order.begin(), order.begin() + maxInfluences);
  std::sort(support.begin(), support.end());
  return fitOnSimplex(B, b, lambda, prior, support);
}

FittedWeightSolver::FittedWeightSolver(FitOptions options) : options_(options) {}

Eigen::MatrixXd FittedWeightSolver::solve(const Character& character, const Eigen::VectorXi&,
                                          const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  if (progress && !progress(0.0, "fitting")) throw Cancelled();
  const FitTarget target = fitTarget(character);
  const Eigen::MatrixXd& V = character.mesh.V;
  const Eigen::Index n = V.rows();
  const int K = character.skeleton.boneCount();
  const Eigen::Index J = static_cast<Eigen::Index>(target.shapes.size());
  for (const Eigen::MatrixXd& S : target.shapes)
    if (S.rows() != n || S.cols() != 3 || !S.allFinite())
      throw Error("fit: a training shape of " + character.directory.string() + " is not " + std::to_string(n) +
                  " x 3 finite positions");
  const double diagonal = boundingBoxDiagonal(V);
  const double unit = (diagonal > 0 ? diagonal : 1.0) * std::sqrt(static_cast<double>(J));
  const double lambda = options_.smoothness;
  const int passes = lambda > 0 ? 1 + options_.smoothingPasses : 1;
  const std::vector<std::vector<int>> neighbours =
      lambda > 0 ? vertexAdjacency(character.mesh.F, n) : std::vector<std::vector<int>>{};

  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(n, K), previous;
  Eigen::VectorXd limited(n), unrestricted(n), dataLimited(n), dataUnrestricted(n);
  for (int pass = 0; pass < passes; ++pass) {
    if (progress && !progress(static_cast<double>(pass) / passes, "fitting")) throw Cancelled();
    const double passLambda = pass == 0 ? 0.0 : lambda;
    previous = W;
    parallelFor(n, 64, [&](std::int64_t begin, std::int64_t end) {
      Eigen::MatrixXd B(3 * J, K);
      Eigen::VectorXd b(3 * J), prior = Eigen::VectorXd::Zero(K);
      for (std::int64_t v = begin; v < end; ++v) {
        const Eigen::Index i = static_cast<Eigen::Index>(v);
        const Eigen::Vector4d x = V.row(i).transpose().homogeneous();
        for (Eigen::Index j = 0; j < J; ++j) {
          const auto& affine = target.poses[static_cast<std::size_t>(j)].affine;
          for (int k = 0; k < K; ++k) B.block<3, 1>(3 * j, k) = affine[static_cast<std::size_t>(k)] * x / unit;
          b.segment<3>(3 * j) = target.shapes[static_cast<std::size_t>(j)].row(i).transpose() / unit;
        }
        if (passLambda > 0) {
          const auto& around = neighbours[static_cast<std::size_t>(i)];
          prior.setZero();
          if (around.empty()) {
            prior = previous.row(i).transpose();
          } else {
            for (int m : around) prior += previous.row(m).transpose();
            prior /= static_cast<double>(around.size());
          }
        }
        Eigen::VectorXd wFull;
        const Eigen::VectorXd w = fitWithInfluenceLimit(B, b, passLambda, prior, options_.maxInfluences, &wFull);
        W.row(i) = w.transpose();
        limited(i) = simplexObjective(B, b, passLambda, prior, w);
        unrestricted(i) = simplexObjective(B, b, passLambda, prior, wFull);
        dataLimited(i) = (B * w - b).squaredNorm();
        dataUnrestricted(i) = (B * wFull - b).squaredNorm();
      }
    });
  }
  report_ = {};
  report_.shapes = static_cast<int>(J);
  report_.fromExamples = !character.examples.empty();
  report_.passes = passes;
  report_.trainingRmsPercent = n ? 100.0 * std::sqrt(dataLimited.sum() / static_cast<double>(n)) : 0.0;
  report_.unrestrictedRmsPercent = n ? 100.0 * std::sqrt(dataUnrestricted.sum() / static_cast<double>(n)) : 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double gap = limited(i) - unrestricted(i);
    if (gap != 0) ++report_.limitedVertices;
    report_.meanLimitGap += gap;
    report_.largestLimitGap = std::max(report_.largestLimitGap, gap);
  }
  if (n) report_.meanLimitGap /= static_cast<double>(n);
  report_.totalMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (progress && !progress(1.0, "done")) throw Cancelled();
  return W;
}

Statistics FittedWeightSolver::statistics() const {
  const FitReport& r = report_;
  return {{"fitted shapes", static_cast<double>(r.shapes)},
          {"from examples", r.fromExamples ? 1.0 : 0.0},
          {"passes", static_cast<double>(r.passes)},
          {"training rms percent", r.trainingRmsPercent},
          {"unrestricted rms percent", r.unrestrictedRmsPercent},
          {"influence-limited vertices", static_cast<double>(r.limitedVertices)},
          {"mean influence-limit gap", r.meanLimitGap},
          {"largest influence-limit gap", r.largestLimitGap},
          {"total ms", r.totalMs}};
}

WeightSolverInfo FittedWeightSolver::info() {
  WeightSolverInfo info;
  info.name = "fit";
  info.description =
      "LBS weights fitted to the example shapes (or to frames of the character's own skin): the lowest LBS error "
      "on that data";
  info.parameters = {
      ParameterSpec::integer("max-influences", 4, 0, 64,
                             "Non-zero weights per vertex (fit, keep the largest N, refit); 0: no limit"),
      ParameterSpec::number("smoothness", 1e-6, 0, 1,
                            "lambda of the penalty lambda |w_i - mean of the neighbours' w|^2 against the mean "
                            "squared miss in units of the diagonal squared; 0: none"),
      ParameterSpec::integer("smoothing-passes", 5, 1, 50,
                             "Block-Jacobi passes with the smoothness term after the unsmoothed fit")};
  info.capabilities.needsExamples = true;  // a weight solver that learns from Character::examples
  info.create = [](const ParameterSet& p) {
    FitOptions options;
    options.maxInfluences = static_cast<int>(p.integer("max-influences"));
    options.smoothness = p.number("smoothness");
    options.smoothingPasses = static_cast<int>(p.integer("smoothing-passes"));
    return std::make_unique<FittedWeightSolver>(options);
  };
  return info;
}

}  // namespace skinning::plugins
