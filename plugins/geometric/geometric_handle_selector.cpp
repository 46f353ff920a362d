#include "geometric_handle_selector.h"

#include "skinning/geometry/bone_proximity.h"

namespace skinning::plugins {

GeometricHandleSelector::GeometricHandleSelector(GeometricOptions options) : options_(options) {
  if (!(options_.factor >= 1.0)) throw Error("geometric handles: factor must be at least 1");
}

Eigen::VectorXi GeometricHandleSelector::select(const Character& character) {
  const double factor = options_.factor;
  auto capsule = [factor](int bone, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const BoneProximity& proximity,
                          HandleClaims& claims) {
    // The relative tolerance keeps the nearest vertex itself inside for factor = 1.
    const double radius = factor * proximity.nearestVertexDistance(a, b) * (1.0 + 1e-9);
    for (const auto& hit : proximity.verticesWithin(a, b, radius)) claims.claim(hit.vertex, bone, hit.distance);
  };
  return selectAroundBones(character, "geometric", capsule, options_.fillEmpty, report_);
}

HandleSelectorInfo GeometricHandleSelector::info() {
  HandleSelectorInfo info;
  info.name = "geometric";
  info.description = "Vertices closer to the bone than factor x the bone's distance to its nearest vertex";
  info.parameters = {
      ParameterSpec::number(
          "factor", 1.5, 1.0, 100.0,
          "Capsule radius around each bone, relative to the distance from the bone to its nearest vertex"),
      ParameterSpec::flag("fill-empty", true,
                          "A bone left without vertex (its neighbours took them) takes the nearest free vertices")};
  info.create = [](const ParameterSet& p) {
    return std::make_unique<GeometricHandleSelector>(GeometricOptions{p.number("factor"), p.flag("fill-empty")});
  };
  return info;
}

}  // namespace skinning::plugins
