#include "skinning/synthetic.h"

#include <cmath>

#include "skinning/error.h"

namespace skinning {

SyntheticCharacter makeTube(const TubeOptions& o) {
  if (o.bones < 1 || o.ringsPerBone < 2 || o.sides < 3 || !(o.length > 0) || !(o.radius > 0) || o.frames < 1)
    throw Error("makeTube: invalid options");
  const int rings = o.bones * o.ringsPerBone + 1;
  const int n = rings * o.sides + 2;
  SyntheticCharacter result;
  Mesh& mesh = result.character.mesh;
  mesh.V.resize(n, 3);
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < o.sides; ++s) {
      const double phi = 2.0 * M_PI * s / o.sides;
      const double x = o.length * r / (rings - 1);
      const double wave = std::sin(M_PI * x * o.bones / o.length);
      const double radius = o.radius * (1.0 + o.bulge * wave * wave);
      mesh.V.row(r * o.sides + s) << x, radius * std::cos(phi), radius * std::sin(phi);
    }
  const int capStart = rings * o.sides, capEnd = capStart + 1;
  mesh.V.row(capStart) << 0.0, 0.0, 0.0;
  mesh.V.row(capEnd) << o.length, 0.0, 0.0;

  mesh.F.resize(2 * (rings - 1) * o.sides + 2 * o.sides, 3);
  int f = 0;
  auto id = [&](int r, int s) { return r * o.sides + (s % o.sides); };
  for (int r = 0; r + 1 < rings; ++r)
    for (int s = 0; s < o.sides; ++s) {
      // Outward-facing (counter-clockwise seen from outside).
      mesh.F.row(f++) << id(r, s), id(r, s + 1), id(r + 1, s + 1);
      mesh.F.row(f++) << id(r, s), id(r + 1, s + 1), id(r + 1, s);
    }
  for (int s = 0; s < o.sides; ++s) {
    mesh.F.row(f++) << capStart, id(0, s + 1), id(0, s);
    mesh.F.row(f++) << capEnd, id(rings - 1, s), id(rings - 1, s + 1);
  }

  const double boneLength = o.length / o.bones;
  Eigen::MatrixXd heads(o.bones, 3), tails(o.bones, 3);
  Eigen::MatrixXi edges(o.bones - 1, 2);
  for (int k = 0; k < o.bones; ++k) {
    heads.row(k) << k * boneLength, 0, 0;
    tails.row(k) << (k + 1) * boneLength, 0, 0;
    if (k > 0) edges.row(k - 1) << k - 1, k;
  }
  result.character.skeleton = Skeleton(heads, tails, edges);

  result.handles = Eigen::VectorXi::Constant(n, -1);
  for (int v = 0; v < n; ++v) {
    const double x = mesh.V(v, 0);
    const int k = std::min(static_cast<int>(x / boneLength), o.bones - 1);
    const double centre = (k + 0.5) * boneLength;
    if (std::abs(x - centre) <= 0.5 * o.handleFraction * boneLength + 1e-12) result.handles(v) = k;
  }

  std::vector<Eigen::Quaterniond> rotations;
  for (int l = 0; l < o.frames; ++l) {
    const double phase = o.frames == 1 ? 0.0 : static_cast<double>(l) / (o.frames - 1);
    for (int k = 0; k < o.bones; ++k) {
      const double angle =
          (k == 0 ? 0.3 : 1.0) * o.maxBendDegrees * M_PI / 180.0 * std::sin(2.0 * M_PI * phase + 0.6 * k);
      rotations.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ())));
    }
  }
  result.character.animation = Animation(o.bones, std::move(rotations), Eigen::MatrixXd::Zero(o.frames, 3));
  return result;
}

}  // namespace skinning
