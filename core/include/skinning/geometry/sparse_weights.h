#pragma once
// Sparse per-vertex skinning weights and the per-vertex linear blends built on
// them (eq. 3 of the assignment): the part that `lbs`, `dqs`, `perface` and
// `context` share, so a frame costs O(non-zeros) instead of O(#V * K).
//
//   W      #V x K dense weights (input of fromDense)
//   rows   vertex i's influences are bone(j), weight(j) for j in [begin(i), end(i)),
//          the first one the dominant bone (largest weight; of equal ones, the
//          lowest bone index), the others by increasing bone index -- or, when
//          maxInfluences cut the row, by decreasing weight.
//
// Bone transforms are handed to the kernels packed as BoneMatrices: per bone the
// 3 x 4 affine matrix [R | t] of x -> R x + t, column-major, in one 64-byte
// aligned slot of 16 doubles (the kernels' loads then never straddle cache lines
// and a slot's address is a shift of the bone index).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skinning/animation.h"
#include "skinning/mesh.h"
#include "skinning/plugin/parameters.h"
#include "skinning/rotation.h"
#include "skinning/skeleton.h"

namespace skinning {

struct SparseWeightOptions {
  // Keep only the largest `maxInfluences` weights of each vertex (0 keeps all
  // non-zeros); the kept weights are rescaled to the row's original sum.
  int maxInfluences = 0;
  // Weights with |w| <= threshold are dropped (0 drops exact zeros only).
  double threshold = 0.0;
  // Bone that receives weight 1 on a vertex without any influence (a row of
  // zeros), e.g. the skeleton's primary root; -1 makes such a row an error.
  int fallbackBone = -1;
  // Rescale every row to sum 1 (a partition of unity, as eq. 3 assumes); when
  // false, truncated rows keep their original sum.
  bool normalizeRows = true;
};

// What fromDense() found and changed.
struct SparseWeightReport {
  int zeroWeightVertices = 0;      // rows without influence, given to fallbackBone
  int truncatedVertices = 0;       // rows that lost influences to maxInfluences
  int renormalizedVertices = 0;    // rows whose sum was off 1 by more than 1e-9 and were rescaled
  double maxDroppedWeight = 0.0;   // largest weight sum removed from one row
  double maxRowSumError = 0.0;     // max_i |sum_k W(i,k) - 1| of the input
  double averageInfluences = 0.0;  // non-zeros per vertex after compression
};

class SparseWeights {
 public:
  // Compresses W (#V x K). Throws Error for a non-finite entry, for a zero row
  // when options.fallbackBone is -1, for fallbackBone outside [0, K), and for a
  // row that cannot be normalized (influences summing to <= 0).
  static SparseWeights fromDense(const Eigen::MatrixXd& W, const SparseWeightOptions& options = {},
                                 SparseWeightReport* report = nullptr);

  Eigen::Index vertexCount() const { return static_cast<Eigen::Index>(start_.size()) - 1; }
  int boneCount() const { return boneCount_; }
  Eigen::Index nonZeros() const { return static_cast<Eigen::Index>(bone_.size()); }

  int begin(Eigen::Index i) const { return start_[i]; }
  int end(Eigen::Index i) const { return start_[i + 1]; }
  int bone(int j) const { return bone_[j]; }
  double weight(int j) const { return weight_[j]; }
  // The bone with the largest weight of vertex i.
  int dominantBone(Eigen::Index i) const { return bone_[start_[i]]; }

  // Raw arrays for the kernels: #V + 1 row starts, nonZeros() bones and weights.
  const int* starts() const { return start_.data(); }
  const int* bones() const { return bone_.data(); }
  const double* weights() const { return weight_.data(); }

  // Back to #V x K (tests, debugging).
  Eigen::MatrixXd toDense() const;

 private:
  std::vector<int> start_{0};
  std::vector<int> bone_;
  std::vector<double> weight_;
  int boneCount_ = 0;
};

// The weights a Deformer binds with: checks that W is #V x K for the rest mesh
// and skeleton (Error naming `who` otherwise), compresses it with zero rows
// given to the skeleton's primary root, and warns (through skinning::warn)
// about zero-weight and renormalized vertices.
SparseWeights bindWeights(const Eigen::MatrixXd& W, Eigen::Index vertexCount, const Skeleton& skeleton,
                          int maxInfluences, const std::string& who, SparseWeightReport* report = nullptr);

// One packed slot: 12 doubles of [R | t] column-major (or of any per-bone row
// for blendTable), then 4 of padding.
struct alignas(64) PackedRow {
  double value[16];
};
// K bone transforms, one slot each.
using BoneMatrices = std::vector<PackedRow>;
void packBoneMatrices(const std::vector<RigidTransform>& bones, BoneMatrices& packed);
// The pose's full affine transforms (SkeletonPose::affine; stretching joints
// included), or its rigid ones when a caller filled only `bones`.
void packBoneMatrices(const SkeletonPose& pose, BoneMatrices& packed);

// Eq. (3): out.row(i) = (sum_k w_ik [R_k | t_k]) [P.row(i), 1]^T.
// P #V x 3 points (the rest positions for plain LBS); out resized to #V x 3 (it
// must not alias P). Single pass over the non-zeros, no allocation once out has
// the right size.
void linearBlend(const SparseWeights& W, const BoneMatrices& bones, const Eigen::MatrixXd& P, Eigen::MatrixXd& out);

// Single-precision storage (the precision=float32 of lbs and dqs: half the
// bytes a frame streams). weights: W's nonZeros() weights rounded to float
// (floatWeights(W)), in W's order. P #V x 3 points and out #V x 3 (already that
// size: it is a view of the caller's buffer and is not resized; must not alias
// P), both row-major floats. The blend and the transform are computed in double
// as above, each coordinate rounded to float once at the end. Throws Error for
// sizes that do not match W.
std::vector<float> floatWeights(const SparseWeights& W);
void linearBlend(const SparseWeights& W, const std::vector<float>& weights, const BoneMatrices& bones,
                 const PositionsF& P, Eigen::Ref<PositionsF> out);
// The `precision` parameter of the deformers with a float kernel (lbs, dqs):
// "float64" (the default: double storage, as before) or "float32" (weights,
// rest positions and frames stored as floats, computed in double).
ParameterSpec precisionParameter();
// Whether `p` chose precision=float32.
bool singlePrecision(const ParameterSet& p);

// What a deformer with a float kernel keeps between frames: with float32 the
// weights and rest positions as floats (what a frame streams), and the frame
// buffers deform() and deformFloat() convert through, so that neither allocates
// per frame.
struct FloatBinding {
  std::vector<float> weights;  // float32: the SparseWeights' nonZeros() weights, rounded
  PositionsF rest;             // float32: #V x 3 rest positions, rounded
  PositionsF frame;            // float32: deform()'s float frame, before it is widened
  Eigen::MatrixXd frame64;     // float64: deformFloat()'s double frame, before it is rounded
  // Fills weights and rest from W and the rest positions (#V x 3) when
  // `single` (float32), else leaves them empty; empties the frame buffers.
  void bind(const SparseWeights& W, const Eigen::MatrixXd& restPositions, bool single);
};

// The size checks of the float kernels (linearBlend, dualQuaternionBlend): Error
// naming `who` when weights, P or out do not fit W, out's rows are not
// contiguous (a block of a wider array), or out aliases P.
void checkFloatStorage(const SparseWeights& W, const std::vector<float>& weights, const PositionsF& P,
                       const Eigen::Ref<PositionsF>& out, const char* who);

// The blended 3 x 4 affine transform sum_k w_ik [R_k | t_k] of vertex i.
Eigen::Matrix<double, 3, 4> blendedTransform(const SparseWeights& W, const BoneMatrices& bones, Eigen::Index i);

// out (#V x 12, row-major storage: 12 consecutive doubles per vertex) =
// sum_k w_ik table_k for a table of K rows (the first 12 doubles of each slot).
// The generic blend of per-bone quantities (e.g. the quaternion outer products
// of eq. 5).
void blendTable(const SparseWeights& W, const std::vector<PackedRow>& table, double* out);

}  // namespace skinning
