#pragma once
// Weight solver `biharmonic`: unconstrained k-harmonic skinning weights
// (Botsch & Kobbelt 2004 for the biharmonic energy in modeling; Jacobson et al.
// 2011, "Bounded biharmonic weights", section 3, as the baseline BBW improves
// on), k = 1, 2 or 3 (`order`).
//
// For each bone j, w_j minimizes w^T Q w with Q the k-harmonic matrix of
// geometry/polyharmonic.h (k = 1: -L, the harmonic weights; k = 2: L M^-1 L;
// k = 3: -L M^-1 L M^-1 L), with Dirichlet values 1 on the bone's handle
// vertices and 0 on the other bones' handles. One factorization of the free
// block Q_ff (CHOLMOD) solves all K bones as K right-hand sides:
//
//   Q_ff X = -Q_fc C      X #free x K, C #handles x K one-hot
//
// Q 1 = 0, so the rows of X sum to 1 (to rounding). Unlike harmonic weights,
// k >= 2 weights are not bounded: they overshoot below 0 and above 1 away from
// the handles (the artifact BBW's bounds remove; `statistics()` reports the
// largest violation and the share of negative weights). The WeightSolver
// contract wants [0, 1]: the returned weights are clamped and renormalized, as
// libigl users do after igl::harmonic(k); the report says by how much.
//
// Inputs : V #V x 3, F #F x 3 (character.mesh), K bones, handles #V (bone or -1).
// Output : W #V x K, finite, in [0, 1], rows summing to 1, one-hot on handles.
// Real meshes: components without handles take the nearest vertex's row, bones
// without handles get zero weight, degenerate triangles are skipped (all
// warned; geometry/weight_problem.h).
#include "skinning/geometry/weight_domain.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct BiharmonicOptions {
  int order = 2;               // k
  int maxInfluences = 0;       // keep the N largest weights per vertex; 0 keeps all
  VolumeDomainOptions domain;  // surface, or the volume (geometry/weight_domain.h)
};

struct BiharmonicReport {
  int freeVertices = 0, handleVertices = 0, handlelessVertices = 0, degenerateFaces = 0;
  double unityErrorBeforeClamping = 0;  // max_v |sum_j w_j(v) - 1| of the solution
  double largestViolation = 0;          // max distance outside [0, 1] before clamping
  double negativeShare = 0;             // share of the free vertices' weights below -1e-9
  double matrixMs = 0, factorMs = 0, solveMs = 0, totalMs = 0;
  WeightDomainReport domain;  // the tetrahedral mesh (domain=volume)
};

class BiharmonicWeightSolver : public WeightSolver {
 public:
  explicit BiharmonicWeightSolver(BiharmonicOptions options = {});
  // Throws Error as geometry/weight_problem.h's checkWeightProblem, and when the
  // factorization fails; Cancelled when progress returns false.
  Eigen::MatrixXd solve(const Character& character, const Eigen::VectorXi& handles,
                        const ProgressCallback& progress = {}) override;
  const BiharmonicReport& report() const { return report_; }
  // "order", "largest bound violation before clamping", "negative weight share",
  // "partition of unity error before clamping", vertex counts, "matrix ms",
  // "factor ms", "solve ms", "total ms".
  Statistics statistics() const override;
  static WeightSolverInfo info();

 private:
  BiharmonicOptions options_;
  BiharmonicReport report_;
};

}  // namespace skinning::plugins
