#include "skinning/keyed_clip.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "skinning/error.h"
#include "skinning/io/dmat.h"
#include "skinning/io/output_file.h"
#include "skinning/session.h"

namespace skinning {
namespace fs = std::filesystem;

namespace {
const char* const kClipFiles[] = {"pose.dmat", "times.dmat", "rootpos.dmat"};

void checkIndex(const KeyedClip& clip, int i) {
  if (i < 0 || i >= clip.size())
    throw Error("key " + std::to_string(i) + " does not exist (the clip has " + std::to_string(clip.size()) + " keys)");
}
}  // namespace

int PoseKey::posedBoneCount() const {
  return static_cast<int>(std::count_if(bones.begin(), bones.end(), [](const auto& r) { return !r.isIdentity(); }));
}

int KeyedClip::setKey(PoseKey key) {
  if (!std::isfinite(key.time)) throw Error("a key's time must be finite");
  auto same = std::find_if(keys_.begin(), keys_.end(),
                           [&](const PoseKey& k) { return std::abs(k.time - key.time) <= kSameTime; });
  if (same != keys_.end()) keys_.erase(same);
  const auto at =
      std::upper_bound(keys_.begin(), keys_.end(), key.time, [](double t, const PoseKey& k) { return t < k.time; });
  const auto inserted = keys_.insert(at, std::move(key));  // may reallocate: begin() after it
  return static_cast<int>(inserted - keys_.begin());
}

void KeyedClip::removeKey(int i) {
  checkIndex(*this, i);
  keys_.erase(keys_.begin() + i);
}

int KeyedClip::moveKey(int i, double time) {
  checkIndex(*this, i);
  PoseKey key = keys_[static_cast<std::size_t>(i)];
  keys_.erase(keys_.begin() + i);
  key.time = time;
  return setKey(std::move(key));
}

PoseParameters KeyedClip::keyPose(const Skeleton& skeleton, int i) const {
  checkIndex(*this, i);
  const PoseKey& key = keys_[static_cast<std::size_t>(i)];
  PoseParameters p = PoseParameters::rest(skeleton.boneCount());
  applyBoneRotations(skeleton, key.bones, p);
  p.worldTranslation = key.worldTranslation;
  return p;
}

std::shared_ptr<const KeyframeClip> KeyedClip::clip(const Skeleton& skeleton) const {
  if (keys_.empty()) throw Error("the clip has no keys");
  const int K = skeleton.boneCount(), L = size();
  std::vector<Eigen::Quaterniond> rotations;
  rotations.reserve(static_cast<std::size_t>(K) * static_cast<std::size_t>(L));
  Eigen::MatrixXd translations(L, 3);
  std::vector<double> times;
  for (int l = 0; l < L; ++l) {
    const PoseParameters p = keyPose(skeleton, l);
    rotations.insert(rotations.end(), p.local.begin(), p.local.end());
    translations.row(l) = p.worldTranslation.transpose();
    times.push_back(keys_[static_cast<std::size_t>(l)].time);
  }
  return std::make_shared<KeyframeClip>(K, std::move(rotations), std::move(translations), std::move(times));
}

PoseParameters keyedClipAt(const KeyframeClip& clip, double firstKeyTime, double t) {
  return clip.at(std::clamp(t - firstKeyTime, 0.0, clip.duration()));
}

void checkKeyedClipFolder(const fs::path& directory) {
  std::error_code ec;
  if (fs::exists(directory, ec) && !fs::is_directory(directory, ec))
    throw Error(directory.string() + ": a clip is saved into a folder (pose.dmat, times.dmat), not a file");
  if (fs::is_directory(directory, ec))
    for (const auto& entry : fs::directory_iterator(directory, ec)) {
      const std::string name = entry.path().filename().string();
      const bool clipFile = std::find(std::begin(kClipFiles), std::end(kClipFiles), name) != std::end(kClipFiles);
      if (!clipFile && entry.path().extension() == ".dmat" && name.front() != '.')
        throw Error(directory.string() + ": the folder holds " + name +
                    ", which is not a clip's file; save the clip into a folder of its own");
    }
  io::checkWritableDirectory(directory);
}

void writeKeyedClipFolder(const fs::path& directory, const Skeleton& skeleton, const KeyedClip& keys) {
  checkKeyedClipFolder(directory);
  if (keys.empty()) throw Error(directory.string() + ": the clip has no keys");
  const int K = skeleton.boneCount(), L = keys.size();
  Eigen::MatrixXd pose(static_cast<Eigen::Index>(K) * L, 4), times(L, 1), rootpos(L, 3);
  bool moves = false;
  const int root = skeleton.primaryRoot();
  for (int l = 0; l < L; ++l) {
    const PoseParameters p = keys.keyPose(skeleton, l);
    for (int b = 0; b < K; ++b) pose.row(static_cast<Eigen::Index>(l) * K + b) = quaternionToXYZW(p.local[b]);
    times(l, 0) = keys.keys()[static_cast<std::size_t>(l)].time;
    rootpos.row(l) = skeleton.heads().row(root) + p.worldTranslation.transpose();
    moves = moves || !p.worldTranslation.isZero(0);
  }
  io::OutputFolder out(directory, "", ".dmat");
  out.write("pose.dmat", [&](std::ostream& s) { io::writeDmat(s, pose); });
  out.write("times.dmat", [&](std::ostream& s) { io::writeDmat(s, times); });
  if (moves) out.write("rootpos.dmat", [&](std::ostream& s) { io::writeDmat(s, rootpos); });
  out.commit();
}

KeyedClip keysFromAnimation(const Skeleton& skeleton, const Animation& animation, double duration) {
  const int K = skeleton.boneCount();
  if (animation.boneCount() != K)
    throw Error("the animation has " + std::to_string(animation.boneCount()) + " bones, the skeleton " +
                std::to_string(K));
  std::vector<double> times;  // on the timeline of `duration` seconds
  std::vector<PoseParameters> poses;
  if (const PoseClip* clip = animation.clip()) {
    const double scale = clip->duration() > 0 ? duration / clip->duration() : 1.0;
    for (double t : clip->keyTimes()) {
      times.push_back(t * scale);
      poses.push_back(clip->at(t));
    }
  } else {
    const int L = animation.frameCount();
    for (int l = 0; l < L; ++l) {
      times.push_back(L > 1 ? duration * l / (L - 1) : 0.0);
      poses.push_back(animation.frame(l));
    }
  }
  KeyedClip keys;
  for (std::size_t l = 0; l < times.size(); ++l) {
    PoseKey key;
    key.time = times[l];
    key.worldTranslation = poses[l].worldTranslation;
    for (int b = 0; b < K; ++b) key.bones.push_back(boneAngles(skeleton, b, poses[l].local[b]));
    keys.setKey(std::move(key));
  }
  return keys;
}

bool isCharacterFile(const fs::path& path) {
  const std::string extension = path.extension().string();
  return !extension.empty() && extension != ".dmat";
}

fs::path keyedClipFolder(const fs::path& path) {
  if (path.extension() == ".dmat") {
    if (path.filename() != "pose.dmat")
      throw Error(path.string() +
                  ": a course clip is a folder's pose.dmat (with times.dmat beside it); name "
                  "DIR/pose.dmat or DIR");
    return path.parent_path().empty() ? fs::path(".") : path.parent_path();
  }
  return path;
}

KeyedClip readKeyedClip(const Registry& registry, const Skeleton& skeleton, const fs::path& path) {
  if (isCharacterFile(path)) {
    const Character c = loadCharacter(registry, path);
    if (!c.animation) throw Error(path.string() + ": the file has no animation");
    if (c.skeleton.boneCount() != skeleton.boneCount())
      throw Error(path.string() + ": the clip has " + std::to_string(c.skeleton.boneCount()) +
                  " bones, the character " + std::to_string(skeleton.boneCount()));
    return keysFromAnimation(skeleton, *c.animation, c.animation->defaultDuration());
  }
  const fs::path dir = keyedClipFolder(path);
  auto optional = [&](const char* name) {
    std::error_code ec;
    return fs::exists(dir / name, ec) ? dir / name : fs::path();
  };
  const fs::path times = optional("times.dmat");
  const Animation a = Animation::load(skeleton, dir / "pose.dmat", optional("rootpos.dmat"), times);
  KeyedClip keys = keysFromAnimation(skeleton, a, a.defaultDuration());
  if (!times.empty()) {
    // The clip's times start at 0; the file's at its first key.
    const double first = io::readDmat(times)(0, 0);
    KeyedClip shifted;
    for (PoseKey key : keys.keys()) {
      key.time += first;
      shifted.setKey(std::move(key));
    }
    keys = std::move(shifted);
  }
  return keys;
}

}  // namespace skinning
