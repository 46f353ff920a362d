#pragma once
// Skeletal animation as interchange formats store it (glTF 2.0, FBX, Collada):
// a hierarchy of nodes, each with a local translation, rotation and scale (TRS),
// some nodes animated by key tracks with their own key times and interpolation,
// and the skin's joints with their inverse bind matrices.
//
// NodeAnimation evaluates such a clip exactly as the glTF specification does
// (STEP, LINEAR with shortest-arc SLERP for rotations, CUBICSPLINE Hermite
// splines), and expresses the result as the framework's PoseParameters, so every
// deformer and host plays imported clips like the course's animations:
//
//   M_j(t) = G_node(j)(t) * IBM_j            skinning matrix of joint j (glTF)
//   L_b    = M_parent(b)^-1 * M_b            bone b relative to its parent bone
//   L_b(x) = h_b + t_b + q_b S_b (x - h_b)   -> PoseParameters (q_b, t_b, S_b)
//
// so forward kinematics reproduces M_j exactly (up to rounding), whatever the
// joints do (translate, scale, sit below non-joint nodes).
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "skinning/animation.h"
#include "skinning/skeleton.h"

namespace skinning {

enum class Interpolation { Step, Linear, CubicSpline };

// Keys of one property of one node. For CubicSpline, values holds three entries
// per key: in-tangent, value, out-tangent (glTF's layout).
template <class T>
struct KeyTrack {
  std::vector<double> times;  // seconds, strictly increasing
  std::vector<T> values;
  Interpolation interpolation = Interpolation::Linear;
  bool empty() const { return times.empty(); }
};

struct NodeTransform {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  // T * R * S as a 4 x 4 matrix.
  Eigen::Matrix4d matrix() const;
};

struct NodeTracks {
  KeyTrack<Eigen::Vector3d> translation, scale;
  KeyTrack<Eigen::Quaterniond> rotation;
  bool empty() const { return translation.empty() && rotation.empty() && scale.empty(); }
};

// The scene's nodes: parent (-1 for a root) and default local transform of each.
// Nodes may come in any order; a cycle is an error.
struct NodeHierarchy {
  std::vector<int> parent;
  std::vector<NodeTransform> rest;
  std::vector<std::string> names;  // may be empty
};

class NodeAnimation : public PoseClip {
 public:
  // nodes: the hierarchy; jointNodes: the node of each bone (K); inverseBind: K
  // inverse bind matrices; skeleton: the bones (heads in bind space, parents the
  // nearest joint ancestors); tracks: one per node (empty for unanimated ones).
  // Key times are shifted so that the clip starts at its first key. Throws Error
  // on inconsistent sizes, unsorted times, or value counts that do not match.
  NodeAnimation(NodeHierarchy nodes, std::vector<int> jointNodes, std::vector<Eigen::Matrix4d> inverseBind,
                const Skeleton& skeleton, std::vector<NodeTracks> tracks, std::string name = {});

  int boneCount() const override { return static_cast<int>(jointNodes_.size()); }
  double duration() const override { return end_ - start_; }
  std::vector<double> keyTimes() const override;
  PoseParameters at(double seconds) const override;
  const std::string& name() const { return name_; }
  // Key times come from float32 files (glTF, Assimp), converted to seconds:
  // 1e-6 of the largest key time (a few float32 steps), at least 1e-9 s.
  double timePrecision() const override;

  // The clip as the file holds it, for writers that keep it so (node hierarchy,
  // the joints' nodes and inverse bind matrices, every node's tracks with the
  // file's key times and interpolation). at(0) is the file's time fileStart().
  const NodeHierarchy& nodes() const { return nodes_; }
  const std::vector<int>& jointNodes() const { return jointNodes_; }
  const std::vector<Eigen::Matrix4d>& inverseBind() const { return inverseBind_; }
  const std::vector<NodeTracks>& tracks() const { return tracks_; }
  double fileStart() const { return start_; }

  // Every clip's tracks played together on one timeline (glTF files from older
  // exporters split one motion into one animation per joint; the Khronos sample
  // viewer plays them all at once). The clips must share nodes and joints; where
  // two animate the same property of a node, the later one wins.
  static std::shared_ptr<NodeAnimation> combine(const std::vector<std::shared_ptr<const NodeAnimation>>& clips,
                                                const Skeleton& skeleton, std::string name = "together");

  // The glTF skinning matrices G_node(j)(t) * IBM_j of every joint at `seconds`
  // from the first key (K matrices): the reference the PoseParameters reproduce.
  std::vector<Eigen::Matrix4d> skinningMatrices(double seconds) const;
  // Node-local transforms at the file's time `fileSeconds` (not shifted).
  std::vector<NodeTransform> localTransforms(double fileSeconds) const;

 private:
  NodeHierarchy nodes_;
  std::vector<int> order_;  // nodes, parents first
  std::vector<int> jointNodes_;
  std::vector<Eigen::Matrix4d> inverseBind_;
  std::vector<int> boneParent_;
  Eigen::MatrixXd heads_;
  std::vector<NodeTracks> tracks_;
  double start_ = 0, end_ = 0;
  std::string name_;
};

// The first property that both clips animate, as text ("the rotation of node 5
// ('hip')"); empty when they animate different nodes or properties (one motion
// split into one clip per joint, as older exporters write it).
std::string sharedTrack(const NodeAnimation& a, const NodeAnimation& b);

// The rest pose of a node hierarchy as a clip with one key (a file without
// animations still has the pose its nodes are in, which need not be the bind pose).
std::vector<NodeTracks> noTracks(std::size_t nodeCount);

}  // namespace skinning
