#include "skinning/pose_metrics.h"

#include <algorithm>
#include <string>

#include "skinning/error.h"
#include "skinning/metrics.h"
#include "skinning/self_intersections.h"

namespace skinning {

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return NAN;
  const std::size_t k =
      std::min(values.size() - 1, static_cast<std::size_t>(p * static_cast<double>(values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

PoseMeter::PoseMeter(const Mesh& rest, bool countSelfIntersections)
    : rest_(&rest),
      diagonal_(boundingBoxDiagonal(rest.V)),
      edges_(std::make_unique<EdgeDistortionMeter>(rest.V, rest.F)) {
  closed_ = isClosedSurface(rest.F);
  if (countSelfIntersections) crossings_ = std::make_unique<SelfIntersectionMeter>(rest.V, rest.F);
}

PoseMeter::~PoseMeter() = default;
PoseMeter::PoseMeter(PoseMeter&&) noexcept = default;
PoseMeter& PoseMeter::operator=(PoseMeter&&) noexcept = default;

PoseMetrics PoseMeter::operator()(const Eigen::MatrixXd& V, const Eigen::MatrixXd* reference) const {
  const Mesh& rest = *rest_;
  PoseMetrics m;
  if (reference) {
    const DistanceSummary s = summarizeDistances(vertexDistances(V, *reference), diagonal_);
    m.rmsPercent = s.rmsPercent();
    m.maxPercent = s.maxPercent();
    // Angle between the vertex normals of the result and of the reference.
    const Eigen::MatrixXd N = vertexNormals(V, rest.F), T = vertexNormals(*reference, rest.F);
    double sum = 0, largest = 0;
    int counted = 0;
    for (Eigen::Index i = 0; i < N.rows(); ++i) {
      const double nn = N.row(i).norm(), tt = T.row(i).norm();
      if (!(nn > 0) || !(tt > 0)) continue;  // a vertex in no (non-degenerate) triangle
      const double angle = std::acos(std::clamp(N.row(i).dot(T.row(i)) / (nn * tt), -1.0, 1.0)) * 180.0 / M_PI;
      sum += angle;
      largest = std::max(largest, angle);
      ++counted;
    }
    if (counted) {
      m.normalDeviationMean = sum / counted;
      m.normalDeviationMax = largest;
    }
  }
  if (closed_) m.volumeRatio = volumeRatio(rest.V, V, rest.F);
  const Eigen::VectorXd areaChange = vertexAreaChange(rest.V, V, rest.F).cwiseAbs();
  const std::vector<double> area(areaChange.data(), areaChange.data() + areaChange.size());
  m.areaChangeP95 = percentile(area, 0.95);
  m.areaChangeMax = area.empty() ? NAN : areaChange.maxCoeff();
  const Eigen::VectorXd e = (*edges_)(V);
  const std::vector<double> edge(e.data(), e.data() + e.size());
  m.edgeDistortionMean = e.size() ? e.mean() : NAN;
  m.edgeDistortionP95 = percentile(edge, 0.95);
  m.edgeDistortionMax = e.size() ? e.maxCoeff() : NAN;
  if (crossings_) m.selfIntersectingFaces = (*crossings_)(V);
  return m;
}

double boneTwistCollapse(const Skeleton& skeleton, const Eigen::MatrixXd& rest, const Eigen::MatrixXd& V,
                         const SkeletonPose& pose, int bone) {
  if (bone < 0 || bone >= skeleton.boneCount() || bone >= static_cast<int>(pose.affine.size()))
    throw Error("boneTwistCollapse: bone " + std::to_string(bone) + " does not exist (" +
                std::to_string(skeleton.boneCount()) + " bones)");
  return twistCollapse(rest, V, skeleton.heads().row(bone).transpose(), skeleton.tails().row(bone).transpose(),
                       pose.affine[static_cast<std::size_t>(bone)].leftCols<3>());
}

}  // namespace skinning
