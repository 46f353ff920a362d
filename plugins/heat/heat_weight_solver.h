#pragma once
// Weight solver `heat`: bone heat ("automatic weights"), after Baran and
// Popovic 2007, "Automatic Rigging and Animation of 3D Characters" (SIGGRAPH),
// section 4; what Blender's "With Automatic Weights" computes.
//
// The surface is treated as a heat-conducting body and each bone as a heat
// source. For each bone k the weight w_k solves the equilibrium equation
//
//   (-Delta + H) w_k = H p_k        discretized as   (-L + M H) w_k = M H p_k
//
// with L the cotangent Laplacian (geometry/laplacian.h, negative semi-definite),
// M the lumped (barycentric) vertex areas, so -Delta = -M^-1 L, and H diagonal:
//   d_i    the distance from vertex i to its nearest VISIBLE bone (a bone is the
//          segment head -> tail of skinning/skeleton.h);
//   H_ii   c / d_i^2 (the paper's c = 1; parameter heat-constant), 0 when no
//          bone is visible from vertex i;
//   p_k(i) 1 if bone k is vertex i's nearest visible bone, 1/m for each of m
//          bones tied for nearest (distances equal to 1e-9 of the bounding-box
//          diagonal, e.g. the parent and child bone at a joint), else 0.
// Visible: the segment from vertex i to the closest point on the bone crosses no
// triangle of the mesh (a CGAL AABB tree of the triangles, occlusion.cpp).
// Since L 1 = 0 and sum_k p_k = 1 where H_ii > 0, the rows of W sum to 1 up to
// rounding. One matrix serves every bone: it is factored once (SparseCholesky,
// CHOLMOD) and the K bones are solved as K right-hand sides.
//
// Inputs : V #V x 3 and F #F x 3 (character.mesh), K bones (character.skeleton),
//          handles #V bone indices or -1.
// Output : W #V x K, finite, in [0, 1], rows summing to 1, exactly 1 (0) on the
//          bone's own (other bones') handle vertices.
//
// Handles. With no handle vertices (all -1) this is pure Baran-Popovic bone
// heat: the handles are not needed. The WeightSolver contract asks for exact
// one-hot rows on handle vertices, so handle vertices, when given, are
// Dirichlet constraints: their rows are fixed to the one-hot row of their bone
// and the heat equation is solved on the other vertices only (rows of the fixed
// vertices removed, their columns moved to the right-hand side). Near a handle
// the weights then reach 1 exactly, and a bone whose handle is far from the bone
// (a handle selection unlike the bone's geometry) pulls weight towards its
// handle. Bones without handle vertices still get heat weight where they are
// nearest. The rows still sum to 1: the constraints are a partition of unity.
//
// Real meshes, and what happens:
//   - A connected component (over the non-degenerate triangles) where no free
//     vertex sees any bone (e.g. two 49-vertex loose parts of big_vegas, with
//     the bones behind the body's surface) would make the matrix singular (H = 0
//     on it, no constraint): this is where Blender stops with "Bone Heat Weighting:
//     failed to find solution for one or more bones". Here such a component uses
//     the nearest bone regardless of visibility (d_i, H_ii and p_k(i) computed
//     without the visibility test, for all of its free vertices), so it is heated
//     like a part that sees the bone and moves with what it sits on. Counted
//     ("components without a visible bone", their vertices) and reported with
//     warn(). Components where some vertex sees a bone are solved as in the
//     paper: the vertices that see none (H_ii = 0) take the diffused heat of
//     their neighbours.
//   - Degenerate (zero-area) triangles are skipped by the Laplacian, the areas
//     and the visibility tree, counted and reported. A vertex in no
//     non-degenerate triangle has no area: its row is p (its nearest visible
//     bone, or nearest bone), not solved.
//   - d_i is floored at 1e-6 of the bounding-box diagonal, so a vertex on a
//     bone gets a large, finite H_ii.
//   - The cotangent Laplacian of obtuse triangles is not an M-matrix, so weights
//     can leave [0, 1] slightly; they are clamped and the rows renormalized; the
//     partition-of-unity error before that and the largest violation are
//     reported.
//   - If the factorization fails, solve() throws skinning::Error saying so.
// Optionally only the largest `maxInfluences` weights of each vertex are kept
// (rows renormalized).
//
// Deviations from the paper:
//   - The visibility segment starts a tiny step (1e-6 of the diagonal) from the
//     vertex along the segment, so the vertex's own triangles do not block it.
//     The whole segment is also moved that step off the surface, to the side it
//     heads to (inwards along -normal when the bone is behind the surface,
//     outwards otherwise), and ends that step short of the bone: a segment that
//     runs in the surface (from the flat end cap of a tube to the bone head in
//     its centre) would otherwise touch the cap's triangles all along and the
//     cap would see no bone.
//   - The handle constraints and the rule for components without a visible bone
//     (above) are additions.
#include <vector>

#include "skinning/plugin/registry.h"

namespace skinning::plugins {

struct HeatOptions {
  double heatConstant = 1.0;  // c in H_ii = c / d_i^2
  bool visibility = true;     // false: every bone counts as visible
  int maxInfluences = 0;      // keep the N largest weights per vertex; 0 keeps all
};

// What the last solve() measured.
struct HeatReport {
  int vertices = 0, bones = 0;
  int freeVertices = 0;                       // solved for
  int handleVertices = 0;                     // fixed (Dirichlet)
  int isolatedVertices = 0;                   // in no non-degenerate triangle: row = p
  int components = 0;                         // over non-degenerate triangles
  int verticesWithoutVisibleBone = 0;         // free or isolated vertices that see no bone
  int invisibleComponents = 0;                // components where no free vertex sees a bone
  int invisibleComponentVertices = 0;         // and their free vertices (nearest bone used)
  std::vector<int> invisibleComponentLabels;  // which: labels of connectedComponents() of the mesh
                                              // without its degenerate triangles
  int degenerateFaces = 0;
  long long visibilityQueries = 0;           // segment tests against the AABB tree
  double unityErrorBeforeNormalization = 0;  // max_v |sum_k w_k(v) - 1| of the solution
  double largestClampingViolation = 0;       // max distance of a weight outside [0, 1]
  double unityErrorAfterNormalization = 0;   // of the returned weights
  double visibilityMs = 0, laplacianMs = 0, factorMs = 0, solveMs = 0, totalMs = 0;
};

class HeatWeightSolver : public WeightSolver {
 public:
  // Throws Error for heatConstant not finite and positive or maxInfluences < 0.
  explicit HeatWeightSolver(HeatOptions options = {});

  // See the file comment. Throws Error for handles of the wrong size or with a
  // bone index outside [-1, K), a skeleton without bones, a non-finite vertex
  // coordinate, a face index outside [0, #V), and when the factorization fails;
  // Cancelled if progress returns false (stages "visibility", "Laplacian",
  // "factorization", "solve", "assembling weights", "done").
  Eigen::MatrixXd solve(const Character& character, const Eigen::VectorXi& handles,
                        const ProgressCallback& progress = {}) override;

  const HeatReport& report() const { return report_; }
  // The report as named numbers: "vertices without a visible bone",
  // "components without a visible bone", "visibility ms", "factor ms",
  // "solve ms", "partition of unity error before normalization", ...
  Statistics statistics() const override;

  static WeightSolverInfo info();

 private:
  HeatOptions options_;
  HeatReport report_;
};

}  // namespace skinning::plugins
