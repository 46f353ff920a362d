#pragma once
// A clip keyed by hand, as an animator does it: at chosen times the hand pose of
// every bone (twist / bend / side angles about the bone's own axes, see
// bone_posing.h) and the world translation of the root. Between two keys each
// bone is SLERPed along the shortest arc and the translation interpolated
// linearly (a KeyframeClip, animation.h); before the first key the clip holds
// the first, after the last the last.
//
// Files: a course folder's pose.dmat (K*L rows [x y z w], frame-major), times.dmat
// (L x 1 key times in seconds) and, when the root moves, rootpos.dmat (L rows,
// the primary root's head); Animation::load reads them back. keysFromAnimation
// turns any loaded animation (those files, or an imported glTF clip) into keys.
#include <filesystem>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "skinning/animation.h"
#include "skinning/bone_posing.h"
#include "skinning/skeleton.h"

namespace skinning {

class Registry;

struct PoseKey {
  double time = 0;                  // seconds on the host's timeline
  std::vector<BoneRotation> bones;  // K angles, one per bone (identity: not posed)
  Eigen::Vector3d worldTranslation = Eigen::Vector3d::Zero();
  // How many bones this key poses (angles other than zero).
  int posedBoneCount() const;
};

class KeyedClip {
 public:
  // Two times closer than this are the same key (seconds).
  static constexpr double kSameTime = 1e-9;

  // Adds `key`, replacing a key at the same time; returns its index in keys()
  // (sorted by time). Throws Error for a non-finite time.
  int setKey(PoseKey key);
  // Removes key i (0 <= i < size()); throws Error otherwise.
  void removeKey(int i);
  // Moves key i to `time`, replacing another key already there; returns its new index.
  int moveKey(int i, double time);
  void clear() { keys_.clear(); }
  const std::vector<PoseKey>& keys() const { return keys_; }
  int size() const { return static_cast<int>(keys_.size()); }
  bool empty() const { return keys_.empty(); }

  // The pose of key i: the rest pose with its angles applied (applyBoneRotations)
  // and its world translation. Throws Error when the key's bone count is not K.
  PoseParameters keyPose(const Skeleton& skeleton, int i) const;
  // The keys as reference frames at their own times (the first key at clip time 0).
  // Throws Error when there are no keys.
  std::shared_ptr<const KeyframeClip> clip(const Skeleton& skeleton) const;

 private:
  std::vector<PoseKey> keys_;
};

// The pose of `clip` (made by KeyedClip::clip, first key at `firstKeyTime`) at
// timeline time t, clamped to the keys.
PoseParameters keyedClipAt(const KeyframeClip& clip, double firstKeyTime, double t);

// Writes the keys as `directory`/pose.dmat, times.dmat and (when a key moves the
// root) rootpos.dmat, all at once (io::OutputFolder): the folder's other .dmat
// files of an earlier clip are removed. Throws Error when the folder holds .dmat
// files that are not a clip's (a character's W.dmat, ...): nothing is written then.
void writeKeyedClipFolder(const std::filesystem::path& directory, const Skeleton& skeleton, const KeyedClip& keys);
// Throws Error unless writeKeyedClipFolder may write `directory` (hosts check before any work).
void checkKeyedClipFolder(const std::filesystem::path& directory);

// The keys of an animation: one per reference frame, at its time when played over
// `duration` seconds (Animation::sample; an imported clip's own key times for
// duration = its defaultDuration()), each bone's rotation written as angles
// (boneAngles) and the world translation kept.
KeyedClip keysFromAnimation(const Skeleton& skeleton, const Animation& animation, double duration);

// Where a clip is saved or read: a character file the registry reads or writes
// (.glb, .gltf, ...) as is; "DIR/pose.dmat" or "DIR" (no extension): the folder DIR.
// isCharacterFile tells the two apart (by extension: not .dmat, not empty).
bool isCharacterFile(const std::filesystem::path& path);
std::filesystem::path keyedClipFolder(const std::filesystem::path& path);

// Reads keys from a clip file: a character file (glTF, ...: its animation, each key
// time a key), or a course clip (keyedClipFolder: pose.dmat, and times.dmat and
// rootpos.dmat when present: the keys at times.dmat's times; without it the
// frames are spread over the animation's default duration from 0). The file's bones must be the skeleton's (count).
// Throws Error naming the file.
KeyedClip readKeyedClip(const Registry& registry, const Skeleton& skeleton, const std::filesystem::path& path);

}  // namespace skinning
