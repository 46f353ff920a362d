#pragma once
// Weight solver `harmonic`: harmonic skinning weights (assignment
// section 4.2, after Weber et al. 2007, "Context-aware skeletal shape deformation").
//
// For each bone k, w_k solves the Laplace equation L w_k = 0 with the cotangent
// Laplacian L (geometry/laplacian.h) on the vertices outside all handles, with
// Dirichlet values w_k = 1 on the handle H_k and w_k = 0 on every other handle.
// L is assembled once, straight into its free/fixed blocks; the free block is
// factored once (SparseCholesky) and the K bones are solved together as K
// right-hand sides.
//
// Inputs : V #V x 3 and F #F x 3 (character.mesh), K bones (character.skeleton),
//          handles #V bone indices or -1.
// Output : W #V x K, finite, in [0, 1], rows summing to 1, exactly 1 (0) on the
//          bone's own (other bones') handle vertices.
//
// Real meshes, and what happens:
//   - A connected component (over the non-degenerate triangles) with no handle
//     vertex would make the system singular. It is left out of the solve and
//     takes, as a whole, the weight row of the nearest vertex (Euclidean) of a
//     component that has handles: it moves as one piece with the surface it sits
//     next to. warn() says how many components and vertices.
//   - A bone without handle vertices gets zero weight everywhere (warn()).
//   - Degenerate (zero-area) triangles are skipped and counted.
//   - Obtuse triangles can make the harmonic solution leave [0, 1] (by up to
//     0.35 on doozy); the weights are clamped to [0, 1] and the rows
//     renormalized; the largest violation before clamping is reported.
//   - If the factorization fails, solve() throws skinning::Error saying so.
// domain=volume (geometry/weight_domain.h): the same Laplace equation on a
// tetrahedral mesh of each closed component (the tetrahedral cotangent
// Laplacian, tet_laplacian.h), with points sampled along the bones fixed as
// well as the handle vertices; the surface rows are read off.
// Optionally only the largest `maxInfluences` weights of each vertex are kept
// (rows renormalized), as production skinning stores 4 to 8 per vertex.
#include <vector>

#include "skinning/geometry/weight_domain.h"
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct HarmonicOptions {
  int maxInfluences = 0;       // keep the N largest weights per vertex; 0 keeps all
  VolumeDomainOptions domain;  // surface, or the volume (geometry/weight_domain.h)
};

// What the last solve() measured.
struct HarmonicReport {
  int vertices = 0, bones = 0;
  int freeVertices = 0;    // solved for
  int handleVertices = 0;  // fixed (Dirichlet)
  std::vector<int> bonesWithoutHandles;
  int components = 0;            // connected components over non-degenerate triangles
  int handlelessComponents = 0;  // components without a handle vertex, and their vertices
  int handlelessVertices = 0;
  int degenerateFaces = 0;              // skipped by the Laplacian
  double unityErrorBeforeClamping = 0;  // max_v |sum_k w_k(v) - 1| of the harmonic solution
  double largestClampingViolation = 0;  // max distance of a weight outside [0, 1] before clamping
  double unityErrorAfterClamping = 0;   // of the returned weights
  double laplacianMs = 0, factorMs = 0, solveMs = 0, totalMs = 0;
  WeightDomainReport domain;  // the tetrahedral mesh (domain=volume)
};

class HarmonicWeightSolver : public WeightSolver {
 public:
  explicit HarmonicWeightSolver(HarmonicOptions options = {});

  // See the file comment. Throws Error for handles of the wrong size or with a
  // bone index outside [-1, K), for a selection without any handle vertex, for
  // a non-finite vertex coordinate, and when the factorization fails; Cancelled
  // if progress returns false (stages "components", "Laplacian",
  // "factorization", "solve", "assembling weights", "done").
  Eigen::MatrixXd solve(const Character& character, const Eigen::VectorXi& handles,
                        const ProgressCallback& progress = {}) override;

  const HarmonicReport& report() const { return report_; }
  // The report as named numbers: "partition of unity error before clamping",
  // "largest clamping violation", "partition of unity error after clamping",
  // vertex, component and bone counts, and the times "laplacian ms",
  // "factor ms", "solve ms", "total ms".
  Statistics statistics() const override;

  static WeightSolverInfo info();

 private:
  HarmonicOptions options_;
  HarmonicReport report_;
};

}  // namespace skinning::plugins
