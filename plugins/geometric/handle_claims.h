#pragma once
// Shared by the distance-based handle selectors (`geometric`, `cylinder`):
// turning overlapping per-bone claims into disjoint handles, and reporting what
// was selected.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skinning/character.h"
#include "skinning/plugin/interfaces.h"

namespace skinning::plugins {

// Every bone claims vertices at some distance; a vertex claimed by several
// bones goes to the nearest one (the lower bone index on a tie).
class HandleClaims {
 public:
  explicit HandleClaims(Eigen::Index vertexCount);
  void claim(int vertex, int bone, double distance);
  // #V bone indices or -1.
  const Eigen::VectorXi& handles() const { return bone_; }
  // Vertices claimed by more than one bone.
  int contested() const { return contested_; }

 private:
  Eigen::VectorXi bone_;
  Eigen::VectorXd distance_;
  std::vector<char> isContested_;
  int contested_ = 0;
};

// What a selection chose.
struct SelectionReport {
  std::vector<int> boneVertices;  // K: handle vertices of each bone
  std::vector<int> emptyBones;    // bones that got no vertex
  int handleVertices = 0;
  int contested = 0;              // vertices claimed by several bones
  double milliseconds = 0;        // duration of select()

  // "handle vertices", "bones without handles", "contested vertices",
  // "select ms" and "bone k vertices" for each bone k.
  Statistics statistics() const;
};

class BoneProximity;

// Claims the vertices of one bone (head a, tail b) into `claims`, using the
// kd-tree `proximity` over the mesh vertices.
using BoneClaimer = std::function<void(int bone, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const BoneProximity& proximity, HandleClaims& claims)>;

// The common frame of a distance-based selector: checks the character (Error,
// prefixed by `selector`, for a mesh without vertices or a skeleton without
// bones), builds the kd-tree, lets every bone claim, and fills `report`,
// warning (warn()) about the bones that got no vertex. Returns #V bone
// indices or -1.
Eigen::VectorXi selectAroundBones(const Character& character, const std::string& selector,
                                  const BoneClaimer& claimBone, SelectionReport& report);

}  // namespace skinning::plugins
