#include "cylinder_handle_selector.h"

#include "skinning/geometry/bone_proximity.h"

namespace skinning::plugins {
CylinderHandleSelector::CylinderHandleSelector(CylinderOptions options) : options_(options) {
  if (!(options_.radius >= 1.0)) throw Error("cylinder handles: radius must be at least 1");
  if (!(options_.trim >= 0.0 && options_.trim <= 0.45)) throw Error("cylinder handles: trim must be in [0, 0.45]");
  if (options_.separation < 0) throw Error("cylinder handles: separation must be >= 0");
}

Eigen::VectorXi CylinderHandleSelector::select(const Character& character) {
  const Skeleton& skeleton = character.skeleton;
  const CylinderOptions options = options_;
  int trimmedEnds = 0;
  auto cylinder = [&](int bone, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const BoneProximity& proximity,
                      HandleClaims& claims) {
    const double tolerance = 1e-6 * (b - a).norm();
    const bool trimHead = options.trim > 0 && isJoint(skeleton, bone, a, tolerance);
    const bool trimTail = options.trim > 0 && isJoint(skeleton, bone, b, tolerance);
    trimmedEnds += trimHead + trimTail;
    const double from = trimHead ? options.trim : 0.0, to = trimTail ? 1.0 - options.trim : 1.0;
    // Inside the capsule and projecting between the (trimmed) ends = inside the cylinder.
    const Eigen::Vector3d middle = 0.5 * (a + b);
    const double radius = options.radius * proximity.nearestVertexDistance(middle, middle);
    for (const auto& hit : proximity.verticesWithin(a, b, radius))
      if (hit.along >= from && hit.along <= to) claims.claim(hit.vertex, bone, hit.distance);
  };
  const Eigen::VectorXi handles =
      selectAroundBones(character, "cylinder", cylinder, options_.fillEmpty, report_, options_.separation);
  trimmedJointEnds_ = trimmedEnds;
  return handles;
}

Statistics CylinderHandleSelector::statistics() const {
  Statistics statistics = report_.statistics();
  statistics.emplace_back("trimmed joint ends", double(trimmedJointEnds_));
  return statistics;
}

HandleSelectorInfo CylinderHandleSelector::info() {
  HandleSelectorInfo info;
  info.name = "cylinder";
  info.description = "Vertices inside a cylinder around each bone, trimmed at the joints";
  info.parameters = {
      ParameterSpec::number("radius", 2.0, 1.0, 100.0,
                            "Cylinder radius, relative to the distance from the bone to its nearest vertex"),
      ParameterSpec::number("trim", 0.1, 0.0, 0.45,
                            "Fraction of the bone length cut off at each end that is a joint (0: no trimming)"),
      ParameterSpec::flag("fill-empty", true,
                          "A bone whose cylinder holds no vertex takes the nearest free vertices (coarse meshes)"),
      ParameterSpec::integer("separation", 2, 0, 10,
                             "Edge rings freed where the handles of different bones touch, so weights can blend "
                             "there (0: keep them touching)")};
  info.create = [](const ParameterSet& p) {
    return std::make_unique<CylinderHandleSelector>(CylinderOptions{
        p.number("radius"), p.number("trim"), p.flag("fill-empty"), static_cast<int>(p.integer("separation"))});
  };
  return info;
}

}  // namespace skinning::plugins
