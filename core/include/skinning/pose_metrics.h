#pragma once
// The quality of one deformed pose, as `skinning evaluate` reports it per pose
// and the viewer's metrics panel plots it over time: one place computes the
// numbers, so both hosts give the same ones for the same deformation.
//
//   PoseMeter meter(character.mesh, true);          // once per mesh
//   PoseMetrics m = meter(V, &truth);               // per pose; V, truth #V x 3
//   m.twistCollapse = boneTwistCollapse(character.skeleton, character.mesh.V, V, pose, bone);
#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "skinning/animation.h"
#include "skinning/mesh.h"
#include "skinning/skeleton.h"

namespace skinning {

class EdgeDistortionMeter;
class SelfIntersectionMeter;

// One pose's metrics. NaN where a metric does not apply or was not asked for.
struct PoseMetrics {
  double rmsPercent = NAN, maxPercent = NAN;                   // distance to the reference, % of the rest diagonal
  double normalDeviationMean = NAN, normalDeviationMax = NAN;  // angle to the reference's vertex normals, degrees
  double volumeRatio = NAN;                                    // closed meshes only
  double areaChangeP95 = NAN, areaChangeMax = NAN;             // |one-ring area ratio - 1|
  double edgeDistortionMean = NAN, edgeDistortionP95 = NAN, edgeDistortionMax = NAN;  // max |l/l0 - 1| per vertex
  double twistCollapse = NAN;  // smallest cross-section at a joint / rest (1 = none, 0 = collapsed)
  // Triangles crossing another one that do not at rest (SelfIntersectionMeter).
  double selfIntersectingFaces = NAN;
};

// The value below which a fraction p of `values` lies: the element of rank
// round(p * (n - 1)) in ascending order; NaN for no values. p in [0, 1].
double percentile(std::vector<double> values, double p);

// Measures poses of one mesh. What depends on the rest mesh only is found once,
// at construction: its bounding-box diagonal (the distances' 100%), whether F
// is closed (the volume), the rest edge lengths and, when
// countSelfIntersections, the rest mesh's own crossings (CGAL; 13 ms for the
// hand, 51 ms for context-aware, per pose too).
// rest: V #V x 3, F #F x 3 (Error for other shapes, as metrics.h); kept by
// reference, so it must outlive the meter.
class PoseMeter {
 public:
  PoseMeter(const Mesh& rest, bool countSelfIntersections);
  ~PoseMeter();
  PoseMeter(PoseMeter&&) noexcept;
  PoseMeter& operator=(PoseMeter&&) noexcept;

  // V: #V x 3 deformed positions. reference: #V x 3 (what V is compared with:
  // a ground truth, another view), or null for no distances and normal
  // deviations. Fills every field except twistCollapse (boneTwistCollapse);
  // volumeRatio for closed surfaces, selfIntersectingFaces when counted.
  PoseMetrics operator()(const Eigen::MatrixXd& V, const Eigen::MatrixXd* reference) const;

  bool closed() const { return closed_; }
  bool countsSelfIntersections() const { return crossings_ != nullptr; }
  double diagonal() const { return diagonal_; }

 private:
  const Mesh* rest_;
  double diagonal_ = 0;
  bool closed_ = false;
  std::unique_ptr<EdgeDistortionMeter> edges_;
  std::unique_ptr<SelfIntersectionMeter> crossings_;
};

// twistCollapse (metrics.h) of bone `bone` at a pose: its rest head and tail
// and the linear part of pose.affine[bone]. rest, V #V x 3; pose of the
// skeleton (K transforms); bone in [0, K) (Error otherwise).
double boneTwistCollapse(const Skeleton& skeleton, const Eigen::MatrixXd& rest, const Eigen::MatrixXd& V,
                         const SkeletonPose& pose, int bone);

}  // namespace skinning
