#include "skinning/geometry/sparse_weights.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "skinning/error.h"
#include "skinning/geometry/simd.h"
#include "skinning/parallel.h"

namespace skinning {

namespace {

// The report's row statistics over one chunk of rows.
struct RowScan {
  double maxRowSumError = 0, maxDroppedWeight = 0;
  int renormalized = 0;
  bool unnormalizable = false;  // a row that keeps all and sums to ~0 while normalizeRows
};

// fromDense's first pass over rows [b, e) of the column-major n x K matrix W:
// per row its sum, the number and sum of its influences (|w| > threshold), and
// the first largest influence's bone. Then, for the rows that keep all their
// influences (not special: without influence, or cut by maxInfluences),
// kept = count and the scale that normalizes them (when normalizeRows); and the
// chunk's statistics.
SKINNING_SIMD_CLONES
void scanRows(const double* __restrict W, Eigen::Index n, int K, double threshold, int maxInfluences,
              bool normalizeRows, std::int64_t b, std::int64_t e, int* __restrict count, double* __restrict rowSum,
              double* __restrict keptSum, int* __restrict dominant, int* __restrict kept, char* __restrict special,
              double* __restrict scale, RowScan& stats) {
  std::vector<double> largestWeight(static_cast<std::size_t>(e - b), -std::numeric_limits<double>::infinity());
  double* __restrict largest = largestWeight.data();  // row i at i - b
  for (std::int64_t i = b; i < e; ++i) {
    count[i] = 0;
    rowSum[i] = keptSum[i] = 0.0;
    dominant[i] = -1;
  }
  for (int k = 0; k < K; ++k) {
    const double* column = W + static_cast<std::ptrdiff_t>(k) * n;
    for (std::int64_t i = b; i < e; ++i) {
      const double w = column[i];
      const bool influence = std::abs(w) > threshold;
      rowSum[i] += w;
      count[i] += influence ? 1 : 0;
      keptSum[i] += influence ? w : 0.0;
      const bool larger = influence && w > largest[i - b];
      largest[i - b] = larger ? w : largest[i - b];
      dominant[i] = larger ? k : dominant[i];
    }
  }
  double sumError = 0, dropped = 0;
  int renormalized = 0;
  bool unnormalizable = false;
  for (std::int64_t i = b; i < e; ++i) {
    const int c = count[i];
    const bool cut = maxInfluences > 0 && c > maxInfluences;
    special[i] = c == 0 || cut;
    kept[i] = c == 0 ? 1 : (cut ? maxInfluences : c);
    scale[i] = normalizeRows ? 1.0 / keptSum[i] : 1.0;
    const double error = c > 0 ? std::abs(rowSum[i] - 1.0) : 0.0;
    sumError = std::max(sumError, error);
    dropped = std::max(dropped, !special[i] ? std::abs(rowSum[i] - keptSum[i]) : 0.0);
    renormalized += normalizeRows && c > 0 && error > 1e-9 ? 1 : 0;
    unnormalizable = unnormalizable || (!special[i] && normalizeRows && !(keptSum[i] > 1e-12));
  }
  stats.maxRowSumError = std::max(stats.maxRowSumError, sumError);
  stats.maxDroppedWeight = std::max(stats.maxDroppedWeight, dropped);
  stats.renormalized += renormalized;
  stats.unnormalizable = stats.unnormalizable || unnormalizable;
}

// The second pass: row i's influences times scale[i] into its slots, the
// dominant one first, for the rows that are not special. A row in which every
// bone has influence (harmonic weights) puts bone k at a slot that depends on
// k and the dominant bone alone.
SKINNING_SIMD_CLONES
void scatterRows(const double* __restrict W, Eigen::Index n, int K, double threshold, std::int64_t b, std::int64_t e,
                 const int* __restrict start, const int* __restrict count, const int* __restrict dominant,
                 const double* __restrict scale, const char* __restrict special, int* __restrict bone,
                 double* __restrict weight) {
  bool allFull = true;
  for (std::int64_t i = b; i < e; ++i) allFull = allFull && count[i] == K && !special[i];
  if (allFull) {
    for (int k = 0; k < K; ++k) {
      const double* column = W + static_cast<std::ptrdiff_t>(k) * n;
      for (std::int64_t i = b; i < e; ++i) {
        const int d = dominant[i];
        const int slot = start[i] + (k == d ? 0 : k + (k < d ? 1 : 0));
        bone[slot] = k;
        weight[slot] = column[i] * scale[i];
      }
    }
    return;
  }
  std::vector<int> next(start + b, start + e);
  for (std::int64_t i = b; i < e; ++i) ++next[i - b];  // slot 0 is the dominant bone's
  for (int k = 0; k < K; ++k) {
    const double* column = W + static_cast<std::ptrdiff_t>(k) * n;
    for (std::int64_t i = b; i < e; ++i) {
      const double w = column[i];
      if (!(std::abs(w) > threshold) || special[i]) continue;
      const int slot = k == dominant[i] ? start[i] : next[i - b]++;
      bone[slot] = k;
      weight[slot] = w * scale[i];
    }
  }
}

}  // namespace

SparseWeights SparseWeights::fromDense(const Eigen::MatrixXd& W, const SparseWeightOptions& options,
                                       SparseWeightReport* report) {
  const Eigen::Index n = W.rows();
  const int K = static_cast<int>(W.cols());
  if (K == 0 && n > 0) throw Error("sparse weights: the weight matrix has no columns (no bones)");
  if (options.fallbackBone >= K || options.fallbackBone < -1)
    throw Error("sparse weights: fallback bone " + std::to_string(options.fallbackBone) + " is outside 0.." +
                std::to_string(K - 1));
  if (options.maxInfluences < 0) throw Error("sparse weights: maxInfluences must be >= 0");

  // Two passes over chunks of rows, in parallel; W is column-major, so a chunk
  // reads each column's segment contiguously. (1) Per row: the sum, the number
  // of influences above the threshold, their sum and the dominant one; then the
  // row starts (a serial prefix sum). (2) The influences scattered into their
  // rows, rescaled: the dominant bone first, the rest in bone order. A row that
  // maxInfluences cuts is sorted and cut on its own. The same result for any
  // thread count; errors name the first offending row.
  constexpr std::int64_t grain = 2048;  // the hand (4.8k rows) already runs on two cores
  const std::size_t size = static_cast<std::size_t>(n);
  std::vector<int> count(size), dominant(size), kept(size);
  std::vector<double> rowSum(size), keptSum(size), scale(size);
  std::vector<char> special(size);  // rows filled on their own: no influence, or cut
  std::vector<RowScan> scans(static_cast<std::size_t>(chunkCount(n, grain)));
  parallelChunks(n, grain, [&](std::int64_t c, std::int64_t b, std::int64_t e) {
    scanRows(W.data(), n, K, options.threshold, options.maxInfluences, options.normalizeRows, b, e, count.data(),
             rowSum.data(), keptSum.data(), dominant.data(), kept.data(), special.data(), scale.data(),
             scans[static_cast<std::size_t>(c)]);
  });
  // A non-finite entry makes its row's sum non-finite (so does an overflowing
  // sum of finite ones: those rows are looked at entry by entry).
  for (Eigen::Index i = 0; i < n; ++i)
    if (!std::isfinite(rowSum[i]) && !W.row(i).allFinite())
      throw Error("sparse weights: the weight matrix contains NaN or infinite entries");

  SparseWeightReport r;
  bool unnormalizable = false;
  for (const RowScan& scan : scans) {
    r.maxRowSumError = std::max(r.maxRowSumError, scan.maxRowSumError);
    r.maxDroppedWeight = std::max(r.maxDroppedWeight, scan.maxDroppedWeight);
    r.renormalizedVertices += scan.renormalized;
    unnormalizable = unnormalizable || scan.unnormalizable;
  }
  SparseWeights s;
  s.boneCount_ = K;
  s.start_.resize(size + 1);
  s.start_[0] = 0;
  for (Eigen::Index i = 0; i < n; ++i) s.start_[i + 1] = s.start_[i] + kept[i];
  s.bone_.resize(static_cast<std::size_t>(s.start_.back()));
  s.weight_.resize(s.bone_.size());
  int* bone = s.bone_.data();
  double* weight = s.weight_.data();
  const int* start = s.start_.data();

  // The special rows, and the first row that cannot be normalized, in row order.
  std::vector<int> order(static_cast<std::size_t>(K));
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!special[i] && !unnormalizable) continue;
    const int found = count[i];
    if (found == 0) {
      if (options.fallbackBone < 0)
        throw Error("sparse weights: vertex " + std::to_string(i) + " has no bone influence");
      ++r.zeroWeightVertices;
      bone[start[i]] = options.fallbackBone;
      weight[start[i]] = 1.0;
      continue;
    }
    if (special[i]) {
      // Cut by maxInfluences: largest first, stable (equal weights keep the
      // bone order), by an insertion sort (rows hold a handful of influences).
      ++r.truncatedVertices;
      int m = 0;
      for (int k = 0; k < K; ++k)
        if (std::abs(W(i, k)) > options.threshold) order[m++] = k;
      for (int a = 1; a < m; ++a) {
        const int k = order[a];
        int d = a;
        for (; d > 0 && W(i, order[d - 1]) < W(i, k); --d) order[d] = order[d - 1];
        order[d] = k;
      }
      keptSum[i] = 0;
      for (int j = 0; j < kept[i]; ++j) keptSum[i] += W(i, order[j]);
      r.maxDroppedWeight = std::max(r.maxDroppedWeight, std::abs(rowSum[i] - keptSum[i]));
    }
    if (!(keptSum[i] > 1e-12) && (options.normalizeRows || special[i]))
      throw Error("sparse weights: the influences of vertex " + std::to_string(i) + " sum to " +
                  std::to_string(keptSum[i]) + "; they cannot be normalized");
    if (special[i]) {
      const double targetSum = options.normalizeRows ? 1.0 : rowSum[i];
      const double rowScale = targetSum / keptSum[i];
      for (int j = 0; j < kept[i]; ++j) {
        bone[start[i] + j] = order[j];
        weight[start[i] + j] = W(i, order[j]) * rowScale;
      }
    }
  }
  parallelFor(n, grain, [&](std::int64_t b, std::int64_t e) {
    scatterRows(W.data(), n, K, options.threshold, b, e, start, count.data(), dominant.data(), scale.data(),
                special.data(), bone, weight);
  });
  r.averageInfluences = n > 0 ? static_cast<double>(s.bone_.size()) / static_cast<double>(n) : 0.0;
  if (report) *report = r;
  return s;
}

SparseWeights bindWeights(const Eigen::MatrixXd& W, Eigen::Index vertexCount, const Skeleton& skeleton,
                          int maxInfluences, const std::string& who, SparseWeightReport* report) {
  const int K = skeleton.boneCount();
  if (W.rows() != vertexCount || W.cols() != K)
    throw Error(who + ": weights are " + std::to_string(W.rows()) + " x " + std::to_string(W.cols()) +
                ", expected #V x K = " + std::to_string(vertexCount) + " x " + std::to_string(K));
  SparseWeightOptions options;
  options.maxInfluences = maxInfluences;
  options.fallbackBone = skeleton.primaryRoot();
  SparseWeightReport r;
  SparseWeights s = SparseWeights::fromDense(W, options, &r);
  if (r.zeroWeightVertices > 0)
    warn(who + ": " + std::to_string(r.zeroWeightVertices) +
         " vertices have no bone influence (all weights zero); they follow the root bone " +
         std::to_string(options.fallbackBone));
  if (r.renormalizedVertices > 0)
    warn(who + ": the weights of " + std::to_string(r.renormalizedVertices) +
         " vertices did not sum to 1 (largest error " + std::to_string(r.maxRowSumError) + "); they were rescaled");
  if (report) *report = r;
  return s;
}

Eigen::MatrixXd SparseWeights::toDense() const {
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(vertexCount(), boneCount_);
  for (Eigen::Index i = 0; i < vertexCount(); ++i)
    for (int j = begin(i); j < end(i); ++j) W(i, bone_[j]) += weight_[j];
  return W;
}

void packBoneMatrices(const std::vector<RigidTransform>& bones, BoneMatrices& packed) {
  packed.resize(bones.size());
  for (std::size_t k = 0; k < bones.size(); ++k) {
    Eigen::Map<Eigen::Matrix<double, 3, 4>> M(packed[k].value);
    M.leftCols<3>() = bones[k].rotation.toRotationMatrix();
    M.col(3) = bones[k].translation;
    std::fill(packed[k].value + 12, packed[k].value + 16, 0.0);
  }
}

void packBoneMatrices(const SkeletonPose& pose, BoneMatrices& packed) {
  if (pose.affine.size() != pose.bones.size()) {
    packBoneMatrices(pose.bones, packed);
    return;
  }
  packed.resize(pose.affine.size());
  for (std::size_t k = 0; k < pose.affine.size(); ++k) {
    Eigen::Map<Eigen::Matrix<double, 3, 4>>(packed[k].value) = pose.affine[k];
    std::fill(packed[k].value + 12, packed[k].value + 16, 0.0);
  }
}

namespace {

using simd::v4d;
using simd::v8d;

// Sum of w * M over one row: the 12 doubles of a slot as one 8-wide and one
// 4-wide vector, with four independent accumulator sets so the fused
// multiply-adds of consecutive influences do not wait on each other.
struct Accumulator {
  v8d a = {0, 0, 0, 0, 0, 0, 0, 0};
  v4d b = {0, 0, 0, 0};
  void add(double w, const double* slot) {
    a += w * SKINNING_LOAD8(slot);
    b += w * SKINNING_LOAD4(slot + 8);
  }
  void add(const Accumulator& o) {
    a += o.a;
    b += o.b;
  }
};

// Weight: double, or float (each weight widened to double before it is used).
template <class Weight>
__attribute__((always_inline)) inline Accumulator blendRow(int j, int e, const int* bone, const Weight* w,
                                                           const double* table) {
  Accumulator s0, s1, s2, s3;
  for (; j + 3 < e; j += 4) {
    s0.add(w[j], table + 16 * static_cast<unsigned>(bone[j]));
    s1.add(w[j + 1], table + 16 * static_cast<unsigned>(bone[j + 1]));
    s2.add(w[j + 2], table + 16 * static_cast<unsigned>(bone[j + 2]));
    s3.add(w[j + 3], table + 16 * static_cast<unsigned>(bone[j + 3]));
  }
  for (; j < e; ++j) s0.add(w[j], table + 16 * static_cast<unsigned>(bone[j]));
  s0.add(s1);
  s2.add(s3);
  s0.add(s2);
  return s0;
}

// Real: the storage type of the weights, points and output (double or float);
// the blend and the transform are computed in double, the result rounded once
// to Real. Coordinate c of point i is at X/Y/Z[kStride * i]: the columns of a
// column-major #V x 3 matrix (kStride 1), or x y z interleaved (kStride 3, X, Y,
// Z = P, P + 1, P + 2).
template <class Real, int kStride>
SKINNING_SIMD_CLONES void linearBlendKernel(Eigen::Index begin, Eigen::Index end, const int* start, const int* bone,
                                            const Real* w, const double* M, const Real* X, const Real* Y, const Real* Z,
                                            Real* OX, Real* OY, Real* OZ) {
  for (Eigen::Index i = begin; i < end; ++i) {
    const Accumulator s = blendRow(start[i], start[i + 1], bone, w, M);
    // Column-major [R | t]: a = R00 R10 R20 R01 R11 R21 R02 R12, b = R22 t0 t1 t2.
    const double x = X[kStride * i], y = Y[kStride * i], z = Z[kStride * i];
    OX[kStride * i] = static_cast<Real>(s.a[0] * x + s.a[3] * y + s.a[6] * z + s.b[1]);
    OY[kStride * i] = static_cast<Real>(s.a[1] * x + s.a[4] * y + s.a[7] * z + s.b[2]);
    OZ[kStride * i] = static_cast<Real>(s.a[2] * x + s.a[5] * y + s.b[0] * z + s.b[3]);
  }
}

SKINNING_SIMD_CLONES
void blendTableKernel(Eigen::Index begin, Eigen::Index end, const int* start, const int* bone, const double* w,
                      const double* T, double* out) {
  for (Eigen::Index i = begin; i < end; ++i) {
    const Accumulator s = blendRow(start[i], start[i + 1], bone, w, T);
    SKINNING_STORE8(out + 12 * i, s.a);
    SKINNING_STORE4(out + 12 * i + 8, s.b);
  }
}

void checkBones(const SparseWeights& W, const std::vector<PackedRow>& bones, const char* what) {
  if (bones.size() != static_cast<std::size_t>(W.boneCount()))
    throw Error(std::string(what) + ": " + std::to_string(bones.size()) + " bone rows for weights of " +
                std::to_string(W.boneCount()) + " bones");
}

}  // namespace

void linearBlend(const SparseWeights& W, const BoneMatrices& bones, const Eigen::MatrixXd& P, Eigen::MatrixXd& out) {
  checkBones(W, bones, "linear blend");
  const Eigen::Index n = W.vertexCount();
  if (P.rows() != n || P.cols() != 3)
    throw Error("linear blend: expected " + std::to_string(n) + " x 3 points, got " + std::to_string(P.rows()) + " x " +
                std::to_string(P.cols()));
  if (&out == &P) throw Error("linear blend: output must not alias the input points");
  out.resize(n, 3);
  parallelFor(n, kVertexGrain, [&](std::int64_t b, std::int64_t e) {
    linearBlendKernel<double, 1>(b, e, W.starts(), W.bones(), W.weights(), bones.data()->value, P.col(0).data(),
                                 P.col(1).data(), P.col(2).data(), out.col(0).data(), out.col(1).data(),
                                 out.col(2).data());
  });
}

std::vector<float> floatWeights(const SparseWeights& W) {
  return std::vector<float>(W.weights(), W.weights() + W.nonZeros());
}

ParameterSpec precisionParameter() {
  return ParameterSpec::choice("precision", "float64", {"float64", "float32"},
                               "Storage of the weights, rest positions and frames: float32 halves the bytes a frame "
                               "streams (arithmetic stays in double; error <= 1e-6 of the bounding-box diagonal)");
}

bool singlePrecision(const ParameterSet& p) { return p.text("precision") == "float32"; }

void FloatBinding::bind(const SparseWeights& W, const Eigen::MatrixXd& restPositions, bool single) {
  weights = single ? floatWeights(W) : std::vector<float>();
  rest = single ? PositionsF(restPositions.cast<float>()) : PositionsF();
  frame = PositionsF();
  frame64 = Eigen::MatrixXd();
}

void checkFloatStorage(const SparseWeights& W, const std::vector<float>& weights, const PositionsF& P,
                       const Eigen::Ref<PositionsF>& out, const char* who) {
  const Eigen::Index n = W.vertexCount();
  if (static_cast<Eigen::Index>(weights.size()) != W.nonZeros())
    throw Error(std::string(who) + ": " + std::to_string(weights.size()) + " float weights for " +
                std::to_string(W.nonZeros()) + " non-zeros");
  if (P.rows() != n)
    throw Error(std::string(who) + ": expected " + std::to_string(n) + " x 3 points, got " + std::to_string(P.rows()) +
                " x 3");
  if (out.rows() != n)
    throw Error(std::string(who) + ": the output is " + std::to_string(out.rows()) + " x 3, expected " +
                std::to_string(n) + " x 3 (it is not resized)");
  if (n > 1 && out.outerStride() != 3)
    throw Error(std::string(who) + ": the output rows are " + std::to_string(out.outerStride()) +
                " floats apart; the float kernels write contiguous rows of 3");
  if (n > 0 && out.data() == P.data()) throw Error(std::string(who) + ": output must not alias the input points");
}

void linearBlend(const SparseWeights& W, const std::vector<float>& weights, const BoneMatrices& bones,
                 const PositionsF& P, Eigen::Ref<PositionsF> out) {
  checkBones(W, bones, "linear blend");
  checkFloatStorage(W, weights, P, out, "linear blend");
  const float* p = P.data();
  float* o = out.data();
  parallelFor(W.vertexCount(), kVertexGrain, [&](std::int64_t b, std::int64_t e) {
    linearBlendKernel<float, 3>(b, e, W.starts(), W.bones(), weights.data(), bones.data()->value, p, p + 1, p + 2, o,
                                o + 1, o + 2);
  });
}

Eigen::Matrix<double, 3, 4> blendedTransform(const SparseWeights& W, const BoneMatrices& bones, Eigen::Index i) {
  checkBones(W, bones, "blended transform");
  Eigen::Matrix<double, 3, 4> A = Eigen::Matrix<double, 3, 4>::Zero();
  for (int j = W.begin(i); j < W.end(i); ++j)
    A += W.weight(j) * Eigen::Map<const Eigen::Matrix<double, 3, 4>>(bones[W.bone(j)].value);
  return A;
}

void blendTable(const SparseWeights& W, const std::vector<PackedRow>& table, double* out) {
  checkBones(W, table, "blend table");
  parallelFor(W.vertexCount(), kVertexGrain, [&](std::int64_t b, std::int64_t e) {
    blendTableKernel(b, e, W.starts(), W.bones(), W.weights(), table.data()->value, out);
  });
}

}  // namespace skinning
