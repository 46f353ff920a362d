#include "direct_delta_mush.h"

#include "skinning/rotation.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/SVD>
#include "skinning/parallel.h"

namespace skinning::plugins {
namespace {

constexpr int kOmega = 10;  // upper triangle of a symmetric 4 x 4, row by row
// Index into the 10 numbers of entry (r, c) of the 4 x 4 matrix.
constexpr int kIndex[4][4] = {{0, 1, 2, 3}, {1, 4, 5, 6}, {2, 5, 7, 8}, {3, 6, 8, 9}};

// The 10 distinct entries of u u^T for u = (x, y, z, 1).
void outerProduct(double x, double y, double z, double* o) {
  o[0] = x * x, o[1] = x * y, o[2] = x * z, o[3] = x;
  o[4] = y * y, o[5] = y * z, o[6] = y;
  o[7] = z * z, o[8] = z;
  o[9] = 1.0;
}

void report(const ProgressCallback& progress, double fraction, const char* stage) {
  if (progress && !progress(fraction, stage)) throw Cancelled();
}

struct Entry {
  int vertex = -1, bone = -1;
  double omega[kOmega];
};

}  // namespace

DirectDeltaMush::DirectDeltaMush(DirectDeltaMushOptions options) : options_(options) {
  if (options.iterations < 0) throw Error("ddm: p (iterations) must be >= 0");
  if (!(options.lambda > 0.0) || !std::isfinite(options.lambda)) throw Error("ddm: lambda must be > 0");
  if (!(options.kappa >= 0.0) || !std::isfinite(options.kappa)) throw Error("ddm: kappa must be >= 0");
  if (!(options.alpha >= 0.0 && options.alpha < 1.0)) throw Error("ddm: alpha must be in [0, 1)");
  if (!(options.omegaThreshold >= 0.0 && options.omegaThreshold < 1.0))
    throw Error("ddm: omega-threshold must be in [0, 1)");
  if (options.maxInfluences < 0) throw Error("ddm: max-influences must be >= 0");
}

void DirectDeltaMush::bind(const BindInput& input, const ProgressCallback& progress) {
  const auto startTime = std::chrono::steady_clock::now();
  bound_ = false;
  const Mesh& mesh = input.rest;
  const Eigen::Index n = mesh.vertexCount();
  report(progress, 0.0, "ddm: weights");
  SparseWeightReport weightReport;
  const SparseWeights W = bindWeights(input.weights, n, input.skeleton, options_.maxInfluences, "ddm", &weightReport);
  zeroWeight_ = weightReport.zeroWeightVertices;
  const int K = W.boneCount();
  const SmoothingGraph graph = smoothingGraph(mesh.V, mesh.F, options_.weighting, "ddm");
  isolated_ = graph.isolatedVertices;
  clamped_ = graph.clampedEdges;

  const int p = options_.iterations;
  const double alpha = options_.alpha;
  report(progress, 0.02, "ddm: factoring the smoothing matrices");
  ImplicitSmoother rotationSmoother, translationSmoother;
  if (p > 0) rotationSmoother = ImplicitSmoother(graph, options_.lambda, "ddm");
  const bool smoothTranslationWeights = p > 0 && alpha > 0.0 && options_.kappa > 0.0;
  if (smoothTranslationWeights) translationSmoother = ImplicitSmoother(graph, options_.kappa, "ddm");

  // p_i: the smoothed rest positions (the translation column of sum_j Psi_ij).
  Eigen::MatrixXd smoothedRest = mesh.V;
  if (p > 0) rotationSmoother.smooth(smoothedRest, p);

  // Per bone, its vertices and weights (columns of W).
  std::vector<std::vector<std::pair<int, double>>> column(static_cast<std::size_t>(K));
  for (Eigen::Index i = 0; i < n; ++i)
    for (int e = W.begin(i); e < W.end(i); ++e) column[W.bone(e)].emplace_back(static_cast<int>(i), W.weight(e));

  // Psi and w' for groups of bones at once (one solve with many right-hand sides).
  const int group = std::max(1, std::min(K, 8));
  const double threshold = options_.omegaThreshold;
  std::vector<Entry> entries;
  std::vector<Entry> best(static_cast<std::size_t>(n));  // the largest smoothed weight of each vertex
  std::vector<double> bestWeight(static_cast<std::size_t>(n), -1.0);
  std::vector<int> kept(static_cast<std::size_t>(n), 0);
  std::vector<double> keptWeight(static_cast<std::size_t>(n), 0.0);
  Eigen::MatrixXd X, Y;
  for (int first = 0; first < K; first += group) {
    report(progress, 0.05 + 0.9 * first / K, "ddm: smoothing the bones' weights (Omega)");
    const int count = std::min(group, K - first);
    X.setZero(n, kOmega * count);
    Y.setZero(n, count);
    for (int b = 0; b < count; ++b)
      for (const auto& [i, w] : column[first + b]) {
        double o[kOmega];
        outerProduct(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2), o);
        for (int m = 0; m < kOmega; ++m) X(i, kOmega * b + m) = w * o[m];
        Y(i, b) = w;
      }
    if (p > 0) rotationSmoother.smooth(X, p);
    if (smoothTranslationWeights) translationSmoother.smooth(Y, p);
    for (int b = 0; b < count; ++b) {
      const int j = first + b;
      for (Eigen::Index i = 0; i < n; ++i) {
        const double psiWeight = X(i, kOmega * b + 9), smoothedWeight = Y(i, b);
        const bool keep = psiWeight > threshold || (alpha > 0.0 && smoothedWeight > threshold);
        if (!keep && !(psiWeight > bestWeight[i])) continue;
        Entry entry;
        entry.vertex = static_cast<int>(i);
        entry.bone = j;
        double P[kOmega];
        outerProduct(smoothedRest(i, 0), smoothedRest(i, 1), smoothedRest(i, 2), P);
        for (int m = 0; m < kOmega; ++m)
          entry.omega[m] = (1.0 - alpha) * X(i, kOmega * b + m) + alpha * smoothedWeight * P[m];
        if (keep) {
          entries.push_back(entry);
          ++kept[i];
          keptWeight[i] += psiWeight;
        } else {
          best[i] = entry;
          bestWeight[i] = psiWeight;
        }
      }
    }
  }
  report(progress, 0.96, "ddm: packing Omega");
  // A vertex that kept nothing (a threshold above all its smoothed weights)
  // keeps its largest one.
  for (Eigen::Index i = 0; i < n; ++i)
    if (kept[i] == 0) {
      entries.push_back(best[i]);
      ++kept[i];
      keptWeight[i] += std::max(0.0, bestWeight[i]);
    }

  // Compressed rows by vertex (counting sort; the entries come bone by bone, so
  // each row lists its bones in increasing order).
  start_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (Eigen::Index i = 0; i < n; ++i) start_[i + 1] = start_[i] + kept[i];
  bone_.assign(entries.size(), 0);
  omega_.assign(entries.size() * kOmega, 0.0);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (const Entry& e : entries) {
    const int slot = fill[e.vertex]++;
    bone_[slot] = e.bone;
    std::copy_n(e.omega, kOmega, omega_.data() + static_cast<std::size_t>(slot) * kOmega);
  }

  // The per-vertex constants: 1 / s_i, p^_i and the rest offset from p^_i.
  inverseMass_.resize(n);
  centroid_.resize(n, 3);
  offset_.resize(n, 3);
  maxPerVertex_ = 0;
  droppedWeight_ = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = 0, cx = 0, cy = 0, cz = 0;
    for (int e = start_[i]; e < start_[i + 1]; ++e) {
      const double* o = omega_.data() + static_cast<std::size_t>(e) * kOmega;
      cx += o[3], cy += o[6], cz += o[8], s += o[9];
    }
    if (!(s > 0.0) || !std::isfinite(s))
      throw Error("ddm: vertex " + std::to_string(i) + " has no positive smoothed weight (internal error)");
    inverseMass_(i) = 1.0 / s;
    centroid_.row(i) = Eigen::RowVector3d(cx, cy, cz) / s;
    offset_.row(i) = mesh.V.row(i) - centroid_.row(i);
    maxPerVertex_ = std::max(maxPerVertex_, start_[i + 1] - start_[i]);
    droppedWeight_ = std::max(droppedWeight_, 1.0 - keptWeight[i]);
  }
  boneCount_ = K;
  bones_.assign(static_cast<std::size_t>(K), PackedRow{});
  bound_ = true;
  report(progress, 1.0, "ddm: bound");
  bindMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - startTime).count();
}

void DirectDeltaMush::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  stretchWarning_.check(pose, "ddm");
  if (!bound_) throw Error("ddm: deform() called before bind()");
  if (static_cast<int>(pose.bones.size()) != boneCount_)
    throw Error("ddm: pose has " + std::to_string(pose.bones.size()) + " bones, the weights " +
                std::to_string(boneCount_));
  packBoneMatrices(pose.bones, bones_);
  const Eigen::Index n = offset_.rows();
  V.resize(n, 3);
  parallelFor(n, kVertexGrain / 8, [&](std::int64_t chunkBegin, std::int64_t chunkEnd) {
    for (Eigen::Index i = chunkBegin; i < chunkEnd; ++i) {
      // G = sum_j M_j Omega_ij (3 x 4), M_j = [R_j | t_j] column-major in its slot.
      double G[3][4] = {};
      for (int e = start_[i]; e < start_[i + 1]; ++e) {
        const double* m = bones_[bone_[e]].value;
        const double* o = omega_.data() + static_cast<std::size_t>(e) * kOmega;
        for (int c = 0; c < 4; ++c) {
          const double o0 = o[kIndex[0][c]], o1 = o[kIndex[1][c]], o2 = o[kIndex[2][c]], o3 = o[kIndex[3][c]];
          for (int r = 0; r < 3; ++r) G[r][c] += m[r] * o0 + m[3 + r] * o1 + m[6 + r] * o2 + m[9 + r] * o3;
        }
      }
      const double inv = inverseMass_(i);
      const Eigen::Vector3d q(G[0][3] * inv, G[1][3] * inv, G[2][3] * inv);
      const Eigen::Vector3d c = centroid_.row(i).transpose();
      Eigen::Matrix3d A;
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) A(r, k) = G[r][k] * inv - q(r) * c(k);
      const Eigen::Matrix3d R = closestRotation(A);
      const Eigen::Vector3d v = q + R * offset_.row(i).transpose();
      V(i, 0) = v(0);
      V(i, 1) = v(1);
      V(i, 2) = v(2);
    }
  });
}

Statistics DirectDeltaMush::statistics() const {
  const Eigen::Index n = offset_.rows();
  return {{"omegas per vertex", n > 0 ? static_cast<double>(bone_.size()) / static_cast<double>(n) : 0.0},
          {"max omegas per vertex", maxPerVertex_},
          {"dropped weight", droppedWeight_},
          {"isolated vertices", isolated_},
          {"clamped cotangent edges", clamped_},
          {"zero-weight vertices", zeroWeight_},
          {"bind ms", bindMs_}};
}

DeformerInfo DirectDeltaMush::info() {
  DeformerInfo info;
  info.name = "ddm";
  info.description =
      "Direct Delta Mush (Le & Lewis 2019): Delta Mush folded into per-vertex 4x4 weights Omega and a rigid fit per "
      "frame";
  info.parameters = {
      ParameterSpec::integer("p", 20, 0, 50, "Implicit smoothing iterations at bind (0 gives LBS with rigid bones)"),
      ParameterSpec::number("lambda", 3.0, 0.01, 100.0, "Rotation smoothing step of (D + lambda K)^-1 D"),
      ParameterSpec::number("kappa", 1.0, 0.0, 100.0,
                            "Translation smoothing step of the weights w' (0: w' = w); the paper uses kappa < lambda"),
      ParameterSpec::number("alpha", 0.0, 0.0, 0.99,
                            "Blend of the translation term alpha w' P_i into Omega, in [0, 1) (libigl's example: 0.8)"),
      ParameterSpec::choice("weighting", "cotangent", {"cotangent", "uniform"},
                            "Edge weights of the Laplacian: cotangent clamped at zero, or uniform"),
      ParameterSpec::number("omega-threshold", 1e-4, 0.0, 0.5,
                            "Drop Omega_ij where the smoothed weight of bone j at vertex i is below this"),
      ParameterSpec::integer("max-influences", 0, 0, 64,
                             "Keep only the N largest input weights of each vertex (renormalized) before smoothing; "
                             "0 keeps every non-zero weight")};
  info.capabilities.needsExamples = false;
  info.create = [](const ParameterSet& p) {
    DirectDeltaMushOptions o;
    o.iterations = static_cast<int>(p.integer("p"));
    o.lambda = p.number("lambda");
    o.kappa = p.number("kappa");
    o.alpha = p.number("alpha");
    o.weighting = smoothingWeightsFromName(p.text("weighting"), "ddm");
    o.omegaThreshold = p.number("omega-threshold");
    o.maxInfluences = static_cast<int>(p.integer("max-influences"));
    return std::make_unique<DirectDeltaMush>(o);
  };
  return info;
}

}  // namespace skinning::plugins
