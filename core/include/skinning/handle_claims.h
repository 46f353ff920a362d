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

namespace skinning {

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
  std::vector<int> emptyBones;    // bones that got no vertex (after filling, if enabled)
  std::vector<int> filledBones;   // bones whose own rule found no vertex, filled by fillEmptyBones
  int handleVertices = 0;
  int contested = 0;        // vertices claimed by several bones
  int separated = 0;        // handle vertices freed to keep different bones' handles apart
  double milliseconds = 0;  // duration of select()

  // "handle vertices", "bones without handles", "bones filled with nearest
  // vertices", "contested vertices", "vertices freed between bones", "select
  // ms" and "bone k vertices" for each bone k.
  Statistics statistics() const;
};

class BoneProximity;

// Claims the vertices of one bone (head a, tail b) into `claims`, using the
// kd-tree `proximity` over the mesh vertices.
using BoneClaimer = std::function<void(int bone, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const BoneProximity& proximity, HandleClaims& claims)>;

// Whether `point` is where a bone other than `bone` starts or ends (a joint),
// up to `tolerance`.
bool isJoint(const Skeleton& skeleton, int bone, const Eigen::Vector3d& point, double tolerance);

// For every bone of `handles` (#V bone indices or -1) without a vertex, in bone
// order: the vertices that are no bone's handle yet and lie nearest to the bone
// segment (every such vertex within 1.1 x the smallest distance, so the whole
// ring of a tube around a slightly off-centre bone), preferring those that project away from the bone's
// joints (beyond a quarter of the bone length from an end that is a joint);
// only if there are none there, the nearest free vertices anywhere. This makes
// coarse meshes (a glTF tube of three vertex rings) and bones crowded out by
// their neighbours usable by weight solvers. Brute force over the vertices,
// O(#V) per empty bone. Returns the bones it filled; bones stay empty only
// when every vertex is already a handle.
std::vector<int> fillEmptyBones(const Eigen::MatrixXd& V, const Skeleton& skeleton, Eigen::VectorXi& handles);

// Keeps the handles of different bones apart, so that weight solvers have free
// vertices to blend over: where a handle vertex of one bone shares an edge of F
// with a handle vertex of another bone, both are freed (set to -1), then the
// handle vertices next to freed ones, `rings` layers in all: handles that
// touched end 2 * rings + 1 edges apart across the contact (handles that did not
// touch are left as they are). A bone keeps at least one vertex (its last ones
// are never freed). Returns how many vertices were freed. handles: #V bone
// indices or -1; F: #F x 3.
int separateHandles(Eigen::VectorXi& handles, const Eigen::MatrixXi& F, int rings);

// The common frame of a distance-based selector: checks the character (Error,
// prefixed by `selector`, for a mesh without vertices or a skeleton without
// bones), builds the kd-tree, lets every bone claim, fills the bones that got
// no vertex (fillEmptyBones) when `fillEmpty`, and fills `report`, warning
// (warn()) about bones filled or left empty. With separationRings > 0 the
// handles of different bones are kept apart first (separateHandles). Returns
// #V bone indices or -1.
Eigen::VectorXi selectAroundBones(const Character& character, const std::string& selector, const BoneClaimer& claimBone,
                                  bool fillEmpty, SelectionReport& report, int separationRings = 0);

}  // namespace skinning
