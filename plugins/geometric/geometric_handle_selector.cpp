#include "geometric_handle_selector.h"

#include <chrono>

#include "bone_proximity.h"
#include "handle_claims.h"

namespace skinning::plugins {

GeometricHandleSelector::GeometricHandleSelector(GeometricOptions options) : options_(options) {
  if (!(options_.factor >= 1.0)) throw Error("geometric handles: factor must be at least 1");
}

Eigen::VectorXi GeometricHandleSelector::select(const Character& character) {
  const auto start = std::chrono::steady_clock::now();
  const Eigen::MatrixXd& V = character.mesh.V;
  const Skeleton& skeleton = character.skeleton;
  if (V.rows() == 0) throw Error("geometric handles: the mesh has no vertices");
  if (skeleton.boneCount() == 0) throw Error("geometric handles: the skeleton has no bones");

  const BoneProximity proximity(V);
  HandleClaims claims(V.rows());
  for (int k = 0; k < skeleton.boneCount(); ++k) {
    const Eigen::Vector3d a = skeleton.heads().row(k), b = skeleton.tails().row(k);
    // The relative tolerance keeps the nearest vertex itself inside for factor = 1.
    const double radius = options_.factor * proximity.nearestVertexDistance(a, b) * (1.0 + 1e-9);
    for (const auto& hit : proximity.verticesWithin(a, b, radius)) claims.claim(hit.vertex, k, hit.distance);
  }

  statistics_ = reportSelection("geometric", claims.handles(), skeleton.boneCount());
  statistics_.emplace_back("contested vertices", double(claims.contested()));
  statistics_.emplace_back(
      "select ms", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  return claims.handles();
}

HandleSelectorInfo GeometricHandleSelector::info() {
  HandleSelectorInfo info;
  info.name = "geometric";
  info.description = "Vertices closer to the bone than factor x the bone's distance to its nearest vertex";
  info.parameters = {ParameterSpec::number(
      "factor", 1.5, 1.0, 100.0,
      "Capsule radius around each bone, relative to the distance from the bone to its nearest vertex")};
  info.create = [](const ParameterSet& p) {
    return std::make_unique<GeometricHandleSelector>(GeometricOptions{p.number("factor")});
  };
  return info;
}

}  // namespace skinning::plugins
