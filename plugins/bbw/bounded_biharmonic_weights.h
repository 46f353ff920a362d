#pragma once
// Weight solver `bbw`: bounded biharmonic weights (Jacobson, Baran, Popovic,
// Sorkine 2011, "Bounded biharmonic weights for real-time deformation").
//
// The weights of all K bones together minimize the k-harmonic energy
//
//   sum_j  1/2 w_j^T Q w_j        (Q of geometry/polyharmonic.h, order 2 by default)
//
// subject to the constraints of the paper's quadratic program:
//   w_j = 1 on bone j's handle vertices, 0 on the other bones' handles,
//   w_j >= 0 everywhere (with the next line, also w_j <= 1),
//   sum_j w_j = 1 at every vertex (partition of unity, coupling the bones).
//
// The solver: a primal-dual active set method (Hintermueller, Ito & Kunisch
// 2003, "The primal-dual active set strategy as a semismooth Newton method")
// over the project's sparse Cholesky (CHOLMOD). The active set A holds the
// (vertex, bone) pairs fixed at 0. Each iteration solves the equality-
// constrained problem of the current A exactly: at each vertex one free bone
// (its pivot) is eliminated by the partition of unity, which leaves a sparse
// symmetric positive-definite system in the other free pairs; then
//   A := { active pairs whose multiplier is > 0 } u { free pairs below 0 }
// with the multipliers lambda_ij = g_ij - g_i,pivot from the gradient g = Q w.
// It stops when A no longer changes: then every KKT condition holds (weights
// >= 0, multipliers >= 0 on the active pairs, equal gradients on the free
// pairs), i.e. the weights are the QP's minimizer, not an approximation of it.
// The start: each bone alone within [0, 1] (libigl's igl::bbw problem, by the
// same active set strategy, one factorization of the bone's free vertices per
// iteration), from the unconstrained biharmonic solution; its pairs at or below
// `start-threshold` start active. `partition-of-unity=normalize` stops there
// and rescales the rows, as libigl does: faster, but the rows' rescaling is not
// the constrained optimum (the report gives the sums before rescaling). Why this and not an interior-point solver
// (Debian ships Ipopt): the systems stay small because most pairs are active
// (2-6 free bones per vertex), each is a direct solve with the factorization
// code the other solvers use, the result is exact at convergence (no barrier
// parameter, no bound_relax_factor), and it is what libigl does (igl::active_set,
// there per bone and without the coupling).
//
// domain=surface (the default), as in most uses of igl::bbw on surface meshes:
// the energy is that of the surface, so weights may cross thin gaps the volume
// would keep apart (e.g. between fingers that touch). domain=volume, as in the
// paper: the same QP on a tetrahedral mesh of each closed component (TetGen,
// geometry/weight_domain.h), with points along the bones fixed too.
//
// Inputs : V #V x 3, F #F x 3 (character.mesh), K bones, handles #V (bone or -1).
// Output : W #V x K in [0, 1], rows summing to 1, one-hot on handles. Bones
//          without handle vertices get 0 (as in `harmonic`); components without
//          handles take the nearest vertex's row (geometry/weight_problem.h).
#include "skinning/geometry/weight_domain.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct BoundedBiharmonicOptions {
  int order = 2;                 // k of the energy: 1 harmonic, 2 biharmonic, 3 triharmonic
  int maxIterations = 60;        // active set iterations before giving up (the best iterate is kept)
  double startThreshold = 1e-3;  // initial active set: unconstrained weights below this
  int maxInfluences = 0;         // keep the N largest weights per vertex afterwards; 0 keeps all
  bool coupled = true;           // partition of unity as a constraint (false: per bone, then rows rescaled)
  VolumeDomainOptions domain;    // surface, or the volume (geometry/weight_domain.h)
};

struct BoundedBiharmonicReport {
  int iterations = 0;      // of the coupled problem (or the largest of one bone when not coupled)
  int boneIterations = 0;  // the largest number of iterations of one bone alone (the start)
  int bonesNotConverged = 0;
  bool converged = false;
  int lastChanges = 0;             // pairs that entered or left the active set in the last iteration
  int freePairs = 0;               // (vertex, bone) pairs not at 0 in the last solve
  int unknowns = 0;                // size of the last system (free pairs minus one pivot per vertex)
  double largestViolation = 0;     // of 0 <= w <= 1 by the solution, before the final clean-up
  double unityError = 0;           // max |sum_j w_j - 1| of the solution, before the clean-up
  double smallestMultiplier = 0;   // min over active pairs of lambda / max |g| (>= 0 at the optimum)
  double energy = 0;               // sum_j 1/2 w_j^T Q w_j over the free rows (with the handle terms)
  double unconstrainedEnergy = 0;  // the same for the unconstrained (biharmonic) weights
  double factorMs = 0, totalMs = 0;
  WeightDomainReport domain;  // the tetrahedral mesh (domain=volume)
};

class BoundedBiharmonicWeights : public WeightSolver {
 public:
  explicit BoundedBiharmonicWeights(BoundedBiharmonicOptions options = {});
  // Throws Error for the problems of checkWeightProblem and failed
  // factorizations; Cancelled when progress returns false (checked every iteration).
  Eigen::MatrixXd solve(const Character& character, const Eigen::VectorXi& handles,
                        const ProgressCallback& progress = {}) override;
  const BoundedBiharmonicReport& report() const { return report_; }
  // "iterations", "converged", "active set changes in the last iteration",
  // "free pairs", "unknowns", "largest bound violation", "partition of unity
  // error", "smallest relative multiplier", "energy", "unconstrained energy",
  // "factor ms", "total ms".
  Statistics statistics() const override;
  static WeightSolverInfo info();

 private:
  BoundedBiharmonicOptions options_;
  BoundedBiharmonicReport report_;
};

}  // namespace skinning::plugins
