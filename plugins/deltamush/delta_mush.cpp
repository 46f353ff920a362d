#include "delta_mush.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Geometry>

#include "skinning/mesh.h"
#include "skinning/parallel.h"

namespace skinning::plugins {
namespace {

// Area-weighted vertex normals (not normalized) of P over the triangles F, into
// N (#V x 3, resized once).
void accumulateNormals(const Eigen::MatrixXd& P, const Eigen::MatrixXi& F, Eigen::MatrixXd& N) {
  N.resize(P.rows(), 3);
  N.setZero();
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    const double e1x = P(b, 0) - P(a, 0), e1y = P(b, 1) - P(a, 1), e1z = P(b, 2) - P(a, 2);
    const double e2x = P(c, 0) - P(a, 0), e2y = P(c, 1) - P(a, 1), e2z = P(c, 2) - P(a, 2);
    const double nx = e1y * e2z - e1z * e2y, ny = e1z * e2x - e1x * e2z, nz = e1x * e2y - e1y * e2x;
    for (const int v : {a, b, c}) {
      N(v, 0) += nx;
      N(v, 1) += ny;
      N(v, 2) += nz;
    }
  }
}

// The orthonormal frame [t, n x t, n] of vertex i of P, n its normal (row i of
// N), t the direction to neighbour j projected onto the tangent plane. False
// when the edge to j is shorter than sqrt(minLength2) (a part smoothed down to
// a point: its directions would be rounding noise), the normal is tiny against
// that edge (a sliver), or the neighbour lies along the normal.
bool vertexFrame(const Eigen::MatrixXd& P, const Eigen::MatrixXd& N, Eigen::Index i, int j, double minLength2,
                 Eigen::Matrix3d& frame) {
  Eigen::Vector3d n = N.row(i).transpose();
  const Eigen::Vector3d d = (P.row(j) - P.row(i)).transpose();
  const double nn = n.squaredNorm(), dd = d.squaredNorm();
  if (!(dd > minLength2) || !(nn > 1e-12 * dd * dd) || !std::isfinite(nn)) return false;
  n /= std::sqrt(nn);
  Eigen::Vector3d t = d - n * n.dot(d);
  const double tt = t.squaredNorm();
  if (!(tt > 1e-12 * dd)) return false;
  t /= std::sqrt(tt);
  frame.col(0) = t;
  frame.col(1) = n.cross(t);
  frame.col(2) = n;
  return true;
}

void report(const ProgressCallback& progress, double fraction, const char* stage) {
  if (progress && !progress(fraction, stage)) throw Cancelled();
}

}  // namespace

DeltaMush::DeltaMush(DeltaMushOptions options) : options_(options) {
  if (options.iterations < 0) throw Error("deltamush: iterations must be >= 0");
  if (!(options.step > 0.0 && options.step <= 1.0)) throw Error("deltamush: step must be in (0, 1]");
  if (options.maxInfluences < 0) throw Error("deltamush: max-influences must be >= 0");
}

void DeltaMush::bind(const BindInput& input, const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  bound_ = false;
  const Mesh& mesh = input.rest;
  report(progress, 0.0, "deltamush: weights");
  weights_ =
      bindWeights(input.weights, mesh.vertexCount(), input.skeleton, options_.maxInfluences, "deltamush", &report_);
  report(progress, 0.2, "deltamush: smoothing operator");
  const SmoothingGraph graph = smoothingGraph(mesh.V, mesh.F, options_.weighting, "deltamush");
  smoother_ = ExplicitSmoother(graph, options_.step, "deltamush");
  isolated_ = graph.isolatedVertices;
  clamped_ = graph.clampedEdges;
  smoothingNonZeros_ = graph.edgeEntries();
  rest_ = mesh.V;
  faces_ = mesh.F;
  // Frames need edges well above the rounding of the coordinates.
  minLength2_ = std::pow(1e-7 * std::max(boundingBoxDiagonal(rest_), rest_.cwiseAbs().maxCoeff()), 2);

  report(progress, 0.4, "deltamush: smoothing the rest mesh");
  Eigen::MatrixXd smoothedRest;
  smoother_.smooth(rest_, options_.iterations, smoothedRest, scratch_);
  accumulateNormals(smoothedRest, faces_, normals_);

  report(progress, 0.7, "deltamush: frames and deltas");
  const Eigen::Index n = rest_.rows();
  restDelta_ = rest_ - smoothedRest;
  delta_.resize(n, 3);
  reference_.assign(static_cast<std::size_t>(n), -1);
  frameless_ = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Matrix3d frame;
    for (int e = graph.start[i]; e < graph.start[i + 1]; ++e) {
      const int j = graph.neighbour[e];
      if (graph.weight[e] > 0.0 && vertexFrame(smoothedRest, normals_, i, j, minLength2_, frame)) {
        reference_[i] = j;
        break;
      }
    }
    if (reference_[i] >= 0) {
      delta_.row(i) = (frame.transpose() * restDelta_.row(i).transpose()).transpose();
    } else {
      delta_.row(i) = restDelta_.row(i);
      if (graph.degree(i) > 0.0) ++frameless_;  // isolated vertices have no delta: not counted here
    }
  }
  bones_.assign(static_cast<std::size_t>(input.skeleton.boneCount()), PackedRow{});
  degenerate_ = 0;
  bound_ = true;
  report(progress, 1.0, "deltamush: bound");
  bindMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void DeltaMush::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  if (!bound_) throw Error("deltamush: deform() called before bind()");
  if (static_cast<int>(pose.bones.size()) != weights_.boneCount())
    throw Error("deltamush: pose has " + std::to_string(pose.bones.size()) + " bones, the weights " +
                std::to_string(weights_.boneCount()));
  packBoneMatrices(pose, bones_);
  linearBlend(weights_, bones_, rest_, skinned_);
  smoother_.smooth(skinned_, options_.iterations, smoothed_, scratch_);
  accumulateNormals(smoothed_, faces_, normals_);
  const Eigen::Index n = rest_.rows();
  V.resize(n, 3);
  degenerate_ = parallelSum(n, kVertexGrain, 0, [&](std::int64_t chunkBegin, std::int64_t chunkEnd) {
    int degenerate = 0;
    for (Eigen::Index i = chunkBegin; i < chunkEnd; ++i) {
      const int j = reference_[i];
      Eigen::Matrix3d frame;
      Eigen::Vector3d offset;
      if (j >= 0 && vertexFrame(smoothed_, normals_, i, j, minLength2_, frame)) {
        offset = frame * delta_.row(i).transpose();
      } else {
        if (j >= 0) ++degenerate;
        offset = pose.bones[weights_.dominantBone(i)].rotation * restDelta_.row(i).transpose();
      }
      V(i, 0) = smoothed_(i, 0) + offset(0);
      V(i, 1) = smoothed_(i, 1) + offset(1);
      V(i, 2) = smoothed_(i, 2) + offset(2);
    }
    return degenerate;
  });
}

Statistics DeltaMush::statistics() const {
  return {{"influences per vertex", report_.averageInfluences},
          {"zero-weight vertices", report_.zeroWeightVertices},
          {"frameless vertices", frameless_},
          {"isolated vertices", isolated_},
          {"clamped cotangent edges", clamped_},
          {"degenerate frames", degenerate_},
          {"smoothing non-zeros", static_cast<double>(smoothingNonZeros_)},
          {"bind ms", bindMs_}};
}

DeformerInfo DeltaMush::info() {
  DeformerInfo info;
  info.name = "deltamush";
  info.description =
      "Delta Mush (Mancewicz et al. 2014): smooth the LBS result, then add back the rest mesh's detail in local frames";
  info.parameters = {
      ParameterSpec::integer("iterations", 20, 0, 200, "Laplacian smoothing steps (0 gives plain LBS)"),
      ParameterSpec::number("step", 0.5, 0.01, 1.0,
                            "Smoothing step lambda: each step moves a vertex this fraction "
                            "of the way to the weighted mean of its neighbours"),
      ParameterSpec::choice("weighting", "uniform", {"uniform", "cotangent"},
                            "Neighbour weights of the smoothing: uniform, or cotangent clamped at zero"),
      ParameterSpec::integer("max-influences", 0, 0, 64,
                             "Keep only the N largest weights of each vertex (renormalized); 0 keeps every non-zero "
                             "weight")};
  info.capabilities.needsExamples = false;
  info.create = [](const ParameterSet& p) {
    DeltaMushOptions o;
    o.iterations = static_cast<int>(p.integer("iterations"));
    o.step = p.number("step");
    o.weighting = smoothingWeightsFromName(p.text("weighting"), "deltamush");
    o.maxInfluences = static_cast<int>(p.integer("max-influences"));
    return std::make_unique<DeltaMush>(o);
  };
  return info;
}

}  // namespace skinning::plugins
