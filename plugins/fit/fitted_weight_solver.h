#pragma once
// Weight solver `fit`: the linear blend skinning weights that best reproduce
// the character's example shapes, the yardstick of every other weight solver
// (after Le & Deng 2012, "Smooth Skinning Decomposition with Rigid Bones", and
// Landreneau & Schaefer 2010, with the bone transforms known).
//
// Training data (fitTarget):
//   - the example shapes S_j in their poses P_j (Character::examples, egJ.obj +
//     egJ.dmat), when the character has any;
//   - otherwise, for a character with skin weights of its own and an animation
//     (glTF/FBX skins, W.dmat), its own LBS (ownSkinning) at the reference
//     frames of `skinning evaluate` (referencePoses: 30 evenly spaced samples of
//     a clip, both ends included; each frame of a course animation).
//   A character with neither is refused (Error naming what it lacks).
//
// Problem, per vertex i with rest position x_i and the J training shapes v_ij:
//   minimize  E_i(w) = 1/(J d^2) sum_j || sum_k w_k A_k^j [x_i; 1] - v_ij ||^2
//                      + lambda || w - wbar_i ||^2
//   subject to w >= 0, sum_k w_k = 1, at most `max-influences` w_k non-zero,
// where A_k^j are the 3 x 4 bone matrices of pose P_j (forwardKinematics), d is
// the rest mesh's bounding-box diagonal (so the data term is the mean squared
// distance in units of d^2, and lambda is dimensionless) and wbar_i is the
// uniform mean of the weights of i's mesh neighbours.
//
// Smoothness (lambda = `smoothness`, default 1e-6; 0 turns it off): solved by
// block-Jacobi passes. Pass 0 fits every vertex with lambda = 0; each of the
// `smoothing-passes` passes after it solves every vertex's problem exactly with
// wbar_i taken from the previous pass. Each vertex's problem therefore stays
// K-dimensional, and the passes do not depend on the vertex order. lambda = 1e-6
// trades a weight off its neighbours' mean by 1 against a 0.1% (of d) RMS miss.
//
// Each vertex's problem is solved exactly (fitOnSimplex): a primal active-set
// method for the convex quadratic program over the simplex. The equality
// sum w = 1 is eliminated inside each subproblem (w_r = 1 - sum of the others,
// solved by column-pivoting QR of the stacked least-squares matrix, never by
// normal equations), so it holds to rounding, and w >= 0 holds exactly (the
// weights outside the active set are exact zeros). It stops when the
// Karush-Kuhn-Tucker conditions hold: no weight outside the set has a gradient
// below the set's (to 1e-12 relative).
//
// Influence limit (fitWithInfluenceLimit): fit without it; when more than
// `max-influences` weights are non-zero, keep the largest max-influences
// (ties: the lower bone index) as the support and fit again on that support
// alone. The gap of this rule to the unrestricted optimum is reported
// (statistics); the tests compare it with the best support by brute force.
//
// Handles are ignored: the weights are what the data says, not what a handle
// selection prescribes. The plugin declares Capabilities::needsExamples, which
// for a weight solver means "fitted to Character::examples, reads no handles":
// hosts need not select handles for it (ignoresHandles in session.h), the
// conformance suite does not hold it to the handle contract, and `skinning
// evaluate`'s leave-one-out solves it again without the held-out example.
//
// Parallel over vertices (skinning/parallel.h); each vertex is computed alone
// from the previous pass's weights, so the result is bit-identical for any
// thread count.
//
// Inputs : character: rest mesh V #V x 3, F #F x 3, K bones, examples (J >= 1
//          shapes #V x 3 with poses) or own weights #V x K with an animation.
// Output : W #V x K, w >= 0, rows summing to 1 (to 1e-12), at most
//          max-influences non-zeros per row.
#include <string>
#include <vector>

#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct FitOptions {
  int maxInfluences = 4;     // non-zeros per vertex; 0: no limit
  double smoothness = 1e-6;  // lambda; 0: no smoothness term
  int smoothingPasses = 5;   // block-Jacobi passes after the unsmoothed fit (lambda > 0 only)
};

// What the weights are fitted to: J shapes (#V x 3) and their bone transforms.
struct FitTarget {
  std::vector<Eigen::MatrixXd> shapes;
  std::vector<SkeletonPose> poses;
  std::string source;  // "4 example shapes", "30 frames of its own skin (reference frames)"
};
// The examples of `c`, else its own skinning at its reference frames; throws
// Error naming what is missing (examples, own weights, animation).
FitTarget fitTarget(const Character& c);

// One vertex's problem. B: R x K, b: R, prior: K (read only when lambda > 0),
// allowed: sorted bone indices the weights may use (empty: every bone).
// Returns the w (K) minimizing ||B w - b||^2 + lambda ||w - prior||^2 subject
// to w >= 0, sum w = 1 and w_k = 0 outside `allowed`.
Eigen::VectorXd fitOnSimplex(const Eigen::MatrixXd& B, const Eigen::VectorXd& b, double lambda,
                             const Eigen::VectorXd& prior, const std::vector<int>& allowed = {});
// The objective above at w.
double simplexObjective(const Eigen::MatrixXd& B, const Eigen::VectorXd& b, double lambda, const Eigen::VectorXd& prior,
                        const Eigen::VectorXd& w);
// fitOnSimplex with at most maxInfluences non-zeros (0: no limit), by the rule
// in the file comment. unrestricted (optional) receives the fit without the
// limit (K).
Eigen::VectorXd fitWithInfluenceLimit(const Eigen::MatrixXd& B, const Eigen::VectorXd& b, double lambda,
                                      const Eigen::VectorXd& prior, int maxInfluences,
                                      Eigen::VectorXd* unrestricted = nullptr);

// What the last solve() measured.
struct FitReport {
  int shapes = 0;                     // J
  bool fromExamples = false;          // else from the character's own skin
  int passes = 0;                     // including the unsmoothed pass 0
  double trainingRmsPercent = 0;      // sqrt(mean over vertices and shapes of squared distance) / d * 100
  double unrestrictedRmsPercent = 0;  // the same without the influence limit (last pass)
  int limitedVertices = 0;            // vertices whose unrestricted fit had more than max-influences
  double meanLimitGap = 0;            // mean over vertices of E_i(limited) - E_i(unrestricted)
  double largestLimitGap = 0;         // its maximum
  double totalMs = 0;
};

class FittedWeightSolver : public WeightSolver {
 public:
  explicit FittedWeightSolver(FitOptions options = {});

  // See the file comment; `handles` are ignored. Throws Error for a character
  // without training data, Cancelled if progress returns false (stages
  // "fitting" per pass, "done").
  Eigen::MatrixXd solve(const Character& character, const Eigen::VectorXi& handles,
                        const ProgressCallback& progress = {}) override;

  const FitReport& report() const { return report_; }
  // "fitted shapes", "from examples" (1 or 0), "passes", "training rms percent",
  // "unrestricted rms percent", "influence-limited vertices", "mean
  // influence-limit gap", "largest influence-limit gap", "total ms".
  Statistics statistics() const override;

  static WeightSolverInfo info();

 private:
  FitOptions options_;
  FitReport report_;
};

}  // namespace skinning::plugins
