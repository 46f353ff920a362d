#pragma once
// What the weight solvers that fix handle vertices and solve for the rest share
// (`harmonic`, `biharmonic`, `bbw`, `heat`): checking their input, splitting the
// vertices into fixed (handles), free (solved for) and left-out ones (the
// connected components without any handle vertex, whose system would be
// singular), assembling the #V x K result, and bringing solved rows into the
// WeightSolver contract ([0, 1], rows summing to 1).
//
// Shapes: V #V x 3, F #F x 3, handles #V (bone index or -1), K bones.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "skinning/mesh.h"

namespace skinning {

// Throws Error naming `who` for K <= 0, a non-finite coordinate, a face index
// outside [0, #V), handles of the wrong size, a bone index outside [-1, K), and
// (when requireHandles) a selection without any handle vertex.
void checkWeightProblem(const Mesh& mesh, const Eigen::VectorXi& handles, int boneCount, const std::string& who,
                        bool requireHandles = true);

struct HandleSplit {
  Eigen::VectorXi freeIndex;                     // #V: row of v among the free vertices, or -1
  Eigen::VectorXi fixedIndex;                    // #V: row of v among the fixed vertices, or -1
  std::vector<int> freeVertices, fixedVertices;  // the vertices in row order
  std::vector<int> fixedBone;                    // per fixed vertex, its bone
  // The connected components (over the non-degenerate triangles) that hold no
  // handle vertex: their vertices, neither free nor fixed.
  std::vector<std::vector<int>> handlelessComponents;
  int components = 0;  // all connected components
  int handlelessVertexCount() const;
};

// Handles are fixed, the other vertices of components with a handle are free.
HandleSplit splitByHandles(const Mesh& mesh, const Eigen::VectorXi& handles);

// Afc C for the fixed values C (#fixed x K, one-hot rows: 1 on each fixed
// vertex's bone), without forming C: Afc #free x #fixed (or fewer columns), the
// result #free x K. The right-hand sides of the Dirichlet problems.
Eigen::MatrixXd timesFixedValues(const Eigen::SparseMatrix<double>& Afc, const HandleSplit& split, int boneCount);

// The #V x K weights: one-hot rows on the handles, X's rows (#free x K) on the
// free vertices, and on each handle-less component the row of the free or
// fixed vertex nearest to it (Euclidean): it moves as one piece with the
// surface it sits next to.
Eigen::MatrixXd assembleWeights(const Mesh& mesh, const HandleSplit& split, const Eigen::MatrixXd& X, int boneCount);

// max_v |sum_k W(v, k) - 1| (0 for no rows).
double partitionOfUnityError(const Eigen::MatrixXd& W);
// Clamps W to [0, 1] and rescales its rows to sum 1; a row without a positive
// entry goes entirely to its largest one. Returns the largest violation of the
// bounds before clamping.
double clampAndRenormalize(Eigen::MatrixXd& W);
// Keeps the `count` largest weights of each row (0 or >= K: all), rows rescaled.
void keepLargestInfluences(Eigen::MatrixXd& W, int count);

// The warnings a solver gives about a split and its result: handle-less
// components (and what was done with them), bones without handle vertices,
// skipped degenerate triangles. Through skinning::warn, each prefixed by `who`.
void warnAboutSplit(const HandleSplit& split, const Eigen::VectorXi& handles, int boneCount, int degenerateFaces,
                    const std::string& who);

}  // namespace skinning
