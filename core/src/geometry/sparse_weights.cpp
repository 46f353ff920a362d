#include "skinning/geometry/sparse_weights.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <numeric>
#include <string>

#include "skinning/geometry/simd.h"
#include "skinning/error.h"
#include "skinning/parallel.h"

namespace skinning {

SparseWeights SparseWeights::fromDense(const Eigen::MatrixXd& W, const SparseWeightOptions& options,
                                       SparseWeightReport* report) {
  const Eigen::Index n = W.rows();
  const int K = static_cast<int>(W.cols());
  if (K == 0 && n > 0) throw Error("sparse weights: the weight matrix has no columns (no bones)");
  if (!W.allFinite()) throw Error("sparse weights: the weight matrix contains NaN or infinite entries");
  if (options.fallbackBone >= K || options.fallbackBone < -1)
    throw Error("sparse weights: fallback bone " + std::to_string(options.fallbackBone) + " is outside 0.." +
                std::to_string(K - 1));
  if (options.maxInfluences < 0) throw Error("sparse weights: maxInfluences must be >= 0");

  // Rows in chunks, in parallel, each chunk into its own arrays; then joined in
  // order (the same result for any thread count; the first failing row, in row
  // order, is the error reported).
  struct Part {
    std::vector<int> count{}, bone{};
    std::vector<double> weight{};
    SparseWeightReport report{};
    std::exception_ptr error{};
  };
  const std::int64_t grain = 2048;
  std::vector<Part> parts(static_cast<std::size_t>(chunkCount(n, grain)));
  parallelChunks(n, grain, [&](std::int64_t c, std::int64_t b, std::int64_t e) {
    Part& part = parts[static_cast<std::size_t>(c)];
    SparseWeightReport& r = part.report;
    part.count.reserve(static_cast<std::size_t>(e - b));
    std::vector<int> order(static_cast<std::size_t>(K));
    // W is column-major: rows are copied into a buffer a block at a time,
    // reading each column contiguously, instead of K strided loads per row.
    constexpr Eigen::Index kBlock = 64;
    std::vector<double> block(static_cast<std::size_t>(kBlock * K));
    try {
      for (Eigen::Index i = b; i < e; ++i) {
        if ((i - b) % kBlock == 0) {
          const Eigen::Index rows = std::min<Eigen::Index>(kBlock, e - i);
          for (int k = 0; k < K; ++k) {
            const double* column = W.data() + static_cast<std::ptrdiff_t>(k) * n + i;
            for (Eigen::Index r = 0; r < rows; ++r) block[r * K + k] = column[r];
          }
        }
        const double* row = block.data() + ((i - b) % kBlock) * K;
        double rowSum = 0;
        int count = 0;
        for (int k = 0; k < K; ++k) {
          rowSum += row[k];
          if (std::abs(row[k]) > options.threshold) order[count++] = k;
        }
        if (count == 0) {
          if (options.fallbackBone < 0)
            throw Error("sparse weights: vertex " + std::to_string(i) + " has no bone influence");
          ++r.zeroWeightVertices;
          part.bone.push_back(options.fallbackBone);
          part.weight.push_back(1.0);
          part.count.push_back(1);
          continue;
        }
        r.maxRowSumError = std::max(r.maxRowSumError, std::abs(rowSum - 1.0));
        // Largest first, stable (equal weights keep the bone order): an insertion
        // sort, as rows hold a handful of influences (and std::stable_sort would
        // allocate a buffer per row).
        for (int a = 1; a < count; ++a) {
          const int k = order[a];
          int b = a;
          for (; b > 0 && row[order[b - 1]] < row[k]; --b) order[b] = order[b - 1];
          order[b] = k;
        }
        int kept = count;
        if (options.maxInfluences > 0 && count > options.maxInfluences) {
          kept = options.maxInfluences;
          ++r.truncatedVertices;
        }
        double keptSum = 0.0;
        for (int j = 0; j < kept; ++j) keptSum += row[order[j]];
        r.maxDroppedWeight = std::max(r.maxDroppedWeight, std::abs(rowSum - keptSum));
        const double targetSum = options.normalizeRows ? 1.0 : rowSum;
        if (options.normalizeRows && std::abs(rowSum - 1.0) > 1e-9) ++r.renormalizedVertices;
        if (!(keptSum > 1e-12) && (options.normalizeRows || kept < count))
          throw Error("sparse weights: the influences of vertex " + std::to_string(i) + " sum to " +
                      std::to_string(keptSum) + "; they cannot be normalized");
        const double scale = kept < count || options.normalizeRows ? targetSum / keptSum : 1.0;
        for (int j = 0; j < kept; ++j) {
          part.bone.push_back(order[j]);
          part.weight.push_back(row[order[j]] * scale);
        }
        part.count.push_back(kept);
      }
    } catch (...) {
      part.error = std::current_exception();
    }
  });
  SparseWeightReport r;
  SparseWeights s;
  s.boneCount_ = K;
  s.start_.assign(1, 0);
  s.start_.reserve(static_cast<std::size_t>(n) + 1);
  std::size_t total = 0;
  for (const Part& part : parts) {
    if (part.error) std::rethrow_exception(part.error);
    total += part.bone.size();
  }
  s.bone_.reserve(total);
  s.weight_.reserve(total);
  for (const Part& part : parts) {
    for (int c : part.count) s.start_.push_back(s.start_.back() + c);
    s.bone_.insert(s.bone_.end(), part.bone.begin(), part.bone.end());
    s.weight_.insert(s.weight_.end(), part.weight.begin(), part.weight.end());
    r.zeroWeightVertices += part.report.zeroWeightVertices;
    r.truncatedVertices += part.report.truncatedVertices;
    r.renormalizedVertices += part.report.renormalizedVertices;
    r.maxDroppedWeight = std::max(r.maxDroppedWeight, part.report.maxDroppedWeight);
    r.maxRowSumError = std::max(r.maxRowSumError, part.report.maxRowSumError);
  }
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

__attribute__((always_inline)) inline Accumulator blendRow(int j, int e, const int* bone, const double* w,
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

SKINNING_SIMD_CLONES
void linearBlendKernel(Eigen::Index begin, Eigen::Index end, const int* start, const int* bone, const double* w, const double* M,
                       const double* X, const double* Y, const double* Z, double* OX, double* OY, double* OZ) {
  for (Eigen::Index i = begin; i < end; ++i) {
    const Accumulator s = blendRow(start[i], start[i + 1], bone, w, M);
    // Column-major [R | t]: a = R00 R10 R20 R01 R11 R21 R02 R12, b = R22 t0 t1 t2.
    const double x = X[i], y = Y[i], z = Z[i];
    OX[i] = s.a[0] * x + s.a[3] * y + s.a[6] * z + s.b[1];
    OY[i] = s.a[1] * x + s.a[4] * y + s.a[7] * z + s.b[2];
    OZ[i] = s.a[2] * x + s.a[5] * y + s.b[0] * z + s.b[3];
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
    throw Error("linear blend: expected " + std::to_string(n) + " x 3 points, got " + std::to_string(P.rows()) +
                " x " + std::to_string(P.cols()));
  if (&out == &P) throw Error("linear blend: output must not alias the input points");
  out.resize(n, 3);
  parallelFor(n, kVertexGrain, [&](std::int64_t b, std::int64_t e) {
    linearBlendKernel(b, e, W.starts(), W.bones(), W.weights(), bones.data()->value, P.col(0).data(),
                      P.col(1).data(), P.col(2).data(), out.col(0).data(), out.col(1).data(), out.col(2).data());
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
