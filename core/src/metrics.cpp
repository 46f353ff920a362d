#include "skinning/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "skinning/error.h"
#include "skinning/mesh.h"

namespace skinning {
namespace {

// V must be #V x 3; an empty matrix (no rows) may have any number of columns.
void checkPositions(const char* function, const char* name, const Eigen::MatrixXd& V) {
  if (V.rows() > 0 && V.cols() != 3)
    throw Error(std::string(function) + ": " + name + " must be #V x 3, got " + std::to_string(V.rows()) + " x " +
                std::to_string(V.cols()));
}

void checkSameVertices(const char* function, const Eigen::MatrixXd& rest, const Eigen::MatrixXd& deformed,
                       const char* restName = "rest", const char* deformedName = "deformed") {
  checkPositions(function, restName, rest);
  checkPositions(function, deformedName, deformed);
  if (rest.rows() != deformed.rows())
    throw Error(std::string(function) + ": " + restName + " and " + deformedName + " have different vertex counts (" +
                std::to_string(rest.rows()) + " and " + std::to_string(deformed.rows()) + ")");
}

void checkFaceShape(const char* function, const Eigen::MatrixXi& F) {
  if (F.rows() > 0 && F.cols() != 3)
    throw Error(std::string(function) + ": F must be #F x 3, got " + std::to_string(F.rows()) + " x " +
                std::to_string(F.cols()));
}

// Shape of F and every index in [0, vertexCount); the message names the first bad one.
void checkFaces(const char* function, const Eigen::MatrixXi& F, Eigen::Index vertexCount) {
  checkFaceShape(function, F);
  if (F.size() == 0 || (F.minCoeff() >= 0 && F.maxCoeff() < vertexCount)) return;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= vertexCount)
        throw Error(std::string(function) + ": face " + std::to_string(f) + " has vertex index " +
                    std::to_string(F(f, k)) + " outside [0, " + std::to_string(vertexCount) + ")");
}

Eigen::Vector3d position(const Eigen::MatrixXd& V, int i) { return {V(i, 0), V(i, 1), V(i, 2)}; }

// Sum of det(v0, v1, v2) / 6 over the triangles; F already checked against V.
double volumeOf(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  double sixVolume = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    sixVolume += position(V, F(f, 0)).dot(position(V, F(f, 1)).cross(position(V, F(f, 2))));
  return sixVolume / 6.0;
}

// Raises `current` to `value`, letting a NaN through (std::max would drop it).
void raise(double& current, double value) {
  if (!(value <= current)) current = value;
}

}  // namespace

Eigen::VectorXd vertexDistances(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  checkSameVertices("vertexDistances", A, B, "A", "B");
  Eigen::VectorXd d(A.rows());
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    d(i) = (position(A, static_cast<int>(i)) - position(B, static_cast<int>(i))).norm();
  return d;
}

double DistanceSummary::rmsPercent() const { return diagonal > 0 ? 100.0 * rms / diagonal : 0.0; }

double DistanceSummary::maxPercent() const { return diagonal > 0 ? 100.0 * max / diagonal : 0.0; }

DistanceSummary summarizeDistances(const Eigen::VectorXd& d, double diagonal) {
  DistanceSummary summary;
  summary.diagonal = diagonal;
  if (d.size() == 0) return summary;
  double sumOfSquares = 0.0;
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    sumOfSquares += d(i) * d(i);
    const bool firstNan = std::isnan(d(i)) && !std::isnan(summary.max);
    if (summary.maxVertex < 0 || d(i) > summary.max || firstNan) {
      summary.max = d(i);
      summary.maxVertex = static_cast<int>(i);
    }
  }
  summary.rms = std::sqrt(sumOfSquares / static_cast<double>(d.size()));
  return summary;
}

Eigen::VectorXd vertexAreaChange(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& deformed,
                                 const Eigen::MatrixXi& F) {
  checkSameVertices("vertexAreaChange", rest, deformed);
  checkFaces("vertexAreaChange", F, rest.rows());
  // One-ring areas, doubled (the factor cancels in the ratio).
  Eigen::VectorXd restArea = Eigen::VectorXd::Zero(rest.rows());
  Eigen::VectorXd deformedArea = Eigen::VectorXd::Zero(rest.rows());
  const Eigen::Matrix3Xd R = rest.transpose(), D = deformed.transpose();  // contiguous vertices
  auto doubleAreaOf = [](const Eigen::Matrix3Xd& P, int i0, int i1, int i2) {
    return (P.col(i1) - P.col(i0)).cross(P.col(i2) - P.col(i0)).norm();
  };
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int i0 = F(f, 0), i1 = F(f, 1), i2 = F(f, 2);
    const double a = doubleAreaOf(R, i0, i1, i2), b = doubleAreaOf(D, i0, i1, i2);
    for (const int i : {i0, i1, i2}) {
      restArea(i) += a;
      deformedArea(i) += b;
    }
  }
  Eigen::VectorXd change(rest.rows());
  for (Eigen::Index i = 0; i < change.size(); ++i)
    change(i) = restArea(i) > 0 ? deformedArea(i) / restArea(i) - 1.0 : 0.0;
  return change;
}

EdgeDistortionMeter::EdgeDistortionMeter(const Eigen::MatrixXd& rest, const Eigen::MatrixXi& F)
    : vertexCount_(rest.rows()) {
  checkPositions("vertexEdgeDistortion", "rest", rest);
  checkFaces("vertexEdgeDistortion", F, rest.rows());
  std::vector<std::pair<int, int>> all;
  all.reserve(static_cast<std::size_t>(3 * F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = F(f, k), j = F(f, (k + 1) % 3);
      if (i != j) all.emplace_back(std::min(i, j), std::max(i, j));
    }
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  for (const auto& [i, j] : all) {
    const double l0 = (rest.row(i) - rest.row(j)).norm();
    if (l0 == 0.0) continue;  // no length to compare with
    edges_.emplace_back(i, j);
    restLength_.push_back(l0);
    inverseRestLength_.push_back(1.0 / l0);
  }
}

Eigen::VectorXd EdgeDistortionMeter::operator()(const Eigen::MatrixXd& deformed) const {
  checkPositions("vertexEdgeDistortion", "deformed", deformed);
  if (deformed.rows() != vertexCount_)
    throw Error("vertexEdgeDistortion: rest and deformed have different vertex counts (" +
                std::to_string(vertexCount_) + " and " + std::to_string(deformed.rows()) + ")");
  Eigen::VectorXd distortion = Eigen::VectorXd::Zero(vertexCount_);
  const Eigen::Matrix3Xd D = deformed.transpose();  // contiguous vertices (V is column-major)
  for (std::size_t e = 0; e < edges_.size(); ++e) {
    const auto [i, j] = edges_[e];
    const double l0 = restLength_[e];
    const double r = std::abs((D.col(i) - D.col(j)).norm() - l0) * inverseRestLength_[e];  // |l / l0 - 1|
    raise(distortion(i), r);
    raise(distortion(j), r);
  }
  return distortion;
}

Eigen::VectorXd vertexEdgeDistortion(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& deformed,
                                     const Eigen::MatrixXi& F) {
  checkSameVertices("vertexEdgeDistortion", rest, deformed);
  return EdgeDistortionMeter(rest, F)(deformed);
}

double signedVolume(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  checkPositions("signedVolume", "V", V);
  checkFaces("signedVolume", F, V.rows());
  return volumeOf(V, F);
}

bool isClosedSurface(const Eigen::MatrixXi& F) {
  checkFaceShape("isClosedSurface", F);
  if (F.rows() == 0) return false;
  if (F.minCoeff() < 0)
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        if (F(f, k) < 0)
          throw Error("isClosedSurface: face " + std::to_string(f) + " has negative vertex index " +
                      std::to_string(F(f, k)));
  const Eigen::Index n = static_cast<Eigen::Index>(F.maxCoeff()) + 1;

  // Bucket the undirected edges {lo, hi} by lo (counting sort, O(#V + #F)),
  // then count each hi within a bucket with a scratch array.
  std::vector<Eigen::Index> start(static_cast<std::size_t>(n) + 1, 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a == b) return false;  // collapsed edge: no second triangle can share it
      ++start[static_cast<std::size_t>(std::min(a, b)) + 1];
    }
  for (std::size_t v = 0; v < static_cast<std::size_t>(n); ++v) start[v + 1] += start[v];
  std::vector<int> hi(static_cast<std::size_t>(start.back()));
  std::vector<Eigen::Index> cursor(start.begin(), start.end() - 1);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      hi[static_cast<std::size_t>(cursor[static_cast<std::size_t>(std::min(a, b))]++)] = std::max(a, b);
    }
  std::vector<int> uses(static_cast<std::size_t>(n), 0);
  for (std::size_t v = 0; v < static_cast<std::size_t>(n); ++v) {
    const auto begin = hi.begin() + start[v], end = hi.begin() + start[v + 1];
    for (auto e = begin; e != end; ++e) ++uses[static_cast<std::size_t>(*e)];
    for (auto e = begin; e != end; ++e)
      if (uses[static_cast<std::size_t>(*e)] != 2) return false;
    for (auto e = begin; e != end; ++e) uses[static_cast<std::size_t>(*e)] = 0;
  }
  return true;
}

double volumeRatio(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& deformed, const Eigen::MatrixXi& F) {
  checkSameVertices("volumeRatio", rest, deformed);
  checkFaces("volumeRatio", F, rest.rows());
  const double restVolume = volumeOf(rest, F);
  const double diagonal = boundingBoxDiagonal(rest);
  if (restVolume == 0.0 || !(std::abs(restVolume) >= 1e-12 * diagonal * diagonal * diagonal))
    return std::numeric_limits<double>::quiet_NaN();
  return volumeOf(deformed, F) / restVolume;
}

Eigen::VectorXi influenceCounts(const Eigen::MatrixXd& W, double threshold) {
  Eigen::VectorXi counts = Eigen::VectorXi::Zero(W.rows());
  for (Eigen::Index k = 0; k < W.cols(); ++k)  // column by column: W is column-major
    for (Eigen::Index i = 0; i < W.rows(); ++i) counts(i) += W(i, k) > threshold ? 1 : 0;
  return counts;
}

double twistCollapse(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& posed, const Eigen::Vector3d& head,
                     const Eigen::Vector3d& tail, const Eigen::Matrix3d& boneLinear) {
  checkPositions("twistCollapse", "rest", rest);
  checkPositions("twistCollapse", "posed", posed);
  if (posed.rows() != rest.rows())
    throw Error("twistCollapse: posed has " + std::to_string(posed.rows()) + " rows, rest " +
                std::to_string(rest.rows()));
  const double length = (tail - head).norm();
  if (!(length > 0)) return NAN;
  const Eigen::Vector3d axis = (tail - head) / length;
  const Eigen::Vector3d posedAxis = (boneLinear * axis).normalized();
  constexpr int kSlices = 8;
  const double band = 0.25 * length;
  // The slice of each vertex in the band (by its rest position), -1 outside.
  std::vector<int> slice(static_cast<std::size_t>(rest.rows()), -1);
  std::vector<Eigen::Vector3d> restCentroid(kSlices, Eigen::Vector3d::Zero()),
      posedCentroid(kSlices, Eigen::Vector3d::Zero());
  std::vector<int> count(kSlices, 0);
  for (Eigen::Index i = 0; i < rest.rows(); ++i) {
    const double along = (rest.row(i).transpose() - head).dot(axis);
    if (along < -band || along >= band) continue;
    const int k = std::clamp(static_cast<int>((along + band) / (2 * band) * kSlices), 0, kSlices - 1);
    slice[static_cast<std::size_t>(i)] = k;
    restCentroid[k] += rest.row(i).transpose();
    posedCentroid[k] += posed.row(i).transpose();
    ++count[k];
  }
  // Per slice: the mean distance of its vertices from the slice's own centre,
  // across the axis, deformed over rest. Measured about the deformed slice's
  // centroid rather than the posed bone, so a method whose surface drifts as a
  // whole (per-face stitching) is not read as a swollen or collapsed joint.
  std::vector<double> restSum(kSlices, 0.0), posedSum(kSlices, 0.0);
  for (Eigen::Index i = 0; i < rest.rows(); ++i) {
    const int k = slice[static_cast<std::size_t>(i)];
    if (k < 0) continue;
    const Eigen::Vector3d x = rest.row(i).transpose() - restCentroid[k] / count[k];
    const Eigen::Vector3d y = posed.row(i).transpose() - posedCentroid[k] / count[k];
    restSum[k] += (x - x.dot(axis) * axis).norm();
    posedSum[k] += (y - y.dot(posedAxis) * posedAxis).norm();
  }
  double smallest = NAN;
  for (int k = 0; k < kSlices; ++k) {
    if (count[k] == 0 || !(restSum[k] > 0)) continue;
    const double ratio = posedSum[k] / restSum[k];
    if (std::isnan(smallest) || ratio < smallest) smallest = ratio;
  }
  return smallest;
}

}  // namespace skinning
