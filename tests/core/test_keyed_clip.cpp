// Hand-keyed clips: keys replaced and moved, SLERP between keys, the course
// files written and read back through Animation::load, and angles from rotations.
#include <gtest/gtest.h>

#include <cmath>

#include "core_test_util.h"
#include "skinning/error.h"
#include "skinning/io/dmat.h"
#include "skinning/keyed_clip.h"
#include "skinning/plugin/registry.h"

using namespace skinning;
using skinning::test::about;
using skinning::test::ScratchFolder;

namespace {

// The distance between two rotations, blind to the sign of the quaternion.
double rotationDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

PoseKey key(double time, const BoneRotation& bone0, const BoneRotation& bone1) { return {time, {bone0, bone1}}; }

// Two keys of the two-bone chain (bones along +x: twist about x; up = y, bend = x cross y = z; side = x cross z = -y).
KeyedClip twoKeys() {
  KeyedClip clip;
  clip.setKey(key(1.5, {0, 0, 0}, {90, 0, 30}));
  clip.setKey(key(0.5, {10, 20, 0}, {-40, 60, 0}));
  return clip;
}

}  // namespace

TEST(KeyedClip, KeysAreSortedReplacedAtTheSameTimeAndMoved) {
  // The index of each new key, also when the list grows (reallocates).
  KeyedClip grown;
  for (int i = 0; i < 20; ++i) EXPECT_EQ(grown.setKey(key(i, {}, {})), i);
  EXPECT_EQ(grown.setKey(key(-1, {}, {})), 0);
  EXPECT_EQ(grown.setKey(key(4.5, {}, {})), 6);
  KeyedClip clip = twoKeys();
  ASSERT_EQ(clip.size(), 2);
  EXPECT_EQ(clip.keys()[0].time, 0.5);
  EXPECT_EQ(clip.keys()[1].time, 1.5);
  EXPECT_EQ(clip.keys()[0].posedBoneCount(), 2);
  // The same time replaces.
  EXPECT_EQ(clip.setKey(key(1.5, {}, {5, 0, 0})), 1);
  ASSERT_EQ(clip.size(), 2);
  EXPECT_EQ(clip.keys()[1].bones[1].twist, 5);
  EXPECT_EQ(clip.keys()[1].posedBoneCount(), 1);
  // Moving the later key before the first reorders; onto the first replaces it.
  EXPECT_EQ(clip.moveKey(1, 0.0), 0);
  EXPECT_EQ(clip.keys()[0].bones[1].twist, 5);
  EXPECT_EQ(clip.moveKey(0, 0.5), 0);
  ASSERT_EQ(clip.size(), 1);
  EXPECT_EQ(clip.keys()[0].bones[1].twist, 5);
  clip.removeKey(0);
  EXPECT_TRUE(clip.empty());
  EXPECT_THROW(clip.removeKey(0), Error);
  EXPECT_THROW(clip.setKey(key(std::nan(""), {}, {})), Error);
  EXPECT_THROW(clip.clip(test::twoBoneChain()), Error);
}

TEST(KeyedClip, KeysAreExactAndSlerpedHalfwayBetween) {
  const Skeleton s = test::twoBoneChain();
  const KeyedClip keys = twoKeys();
  const auto clip = keys.clip(s);
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), bend = Eigen::Vector3d::UnitZ(), side = -Eigen::Vector3d::UnitY();
  // The keys' rotations, computed here from the axes.
  const Eigen::Quaterniond first0 = about(x, 10) * about(bend, 20), first1 = about(x, -40) * about(bend, 60);
  const Eigen::Quaterniond second0 = Eigen::Quaterniond::Identity(), second1 = about(x, 90) * about(side, 30);
  const PoseParameters atFirst = keyedClipAt(*clip, 0.5, 0.5), atSecond = keyedClipAt(*clip, 0.5, 1.5);
  EXPECT_LT(rotationDistance(atFirst.local[0], first0), 1e-12);
  EXPECT_LT(rotationDistance(atFirst.local[1], first1), 1e-12);
  EXPECT_LT(rotationDistance(atSecond.local[0], second0), 1e-12);
  EXPECT_LT(rotationDistance(atSecond.local[1], second1), 1e-12);
  // Before the first key and after the last the clip holds them.
  EXPECT_LT(rotationDistance(keyedClipAt(*clip, 0.5, -3).local[1], first1), 1e-12);
  EXPECT_LT(rotationDistance(keyedClipAt(*clip, 0.5, 9).local[1], second1), 1e-12);
  // Halfway: Eigen's SLERP of the two (both pairs are less than 180 degrees apart).
  const PoseParameters half = keyedClipAt(*clip, 0.5, 1.0);
  EXPECT_LT(rotationDistance(half.local[0], first0.slerp(0.5, second0)), 1e-12);
  EXPECT_LT(rotationDistance(half.local[1], first1.slerp(0.5, second1)), 1e-12);
  const PoseParameters quarter = keyedClipAt(*clip, 0.5, 0.75);
  EXPECT_LT(rotationDistance(quarter.local[1], first1.slerp(0.25, second1)), 1e-12);
}

TEST(KeyedClip, TheCourseFilesLoadBackThroughAnimationLoad) {
  const Skeleton s = test::twoBoneChain();
  KeyedClip keys = twoKeys();
  PoseKey moved = key(2.25, {0, -30, 0}, {0, 0, 45});
  moved.worldTranslation = {0.5, -1, 2};
  keys.setKey(moved);
  ScratchFolder dir("kcl");
  writeKeyedClipFolder(dir / "clip", s, keys);
  const Animation a =
      Animation::load(s, dir / "clip" / "pose.dmat", dir / "clip" / "rootpos.dmat", dir / "clip" / "times.dmat");
  ASSERT_EQ(a.frameCount(), 3);
  ASSERT_NE(a.clip(), nullptr);
  const std::vector<double> times = a.clip()->keyTimes();
  ASSERT_EQ(times.size(), 3u);
  for (int l = 0; l < 3; ++l) {
    EXPECT_NEAR(times[static_cast<std::size_t>(l)], keys.keys()[static_cast<std::size_t>(l)].time - 0.5, 1e-12);
    const PoseParameters expected = keys.keyPose(s, l), loaded = a.clip()->at(times[static_cast<std::size_t>(l)]);
    for (int b = 0; b < 2; ++b) EXPECT_LT(rotationDistance(loaded.local[b], expected.local[b]), 1e-12);
    EXPECT_NEAR((loaded.worldTranslation - expected.worldTranslation).norm(), 0, 1e-12);
  }
  // Back to keys: the same rotations as angles.
  const KeyedClip back = keysFromAnimation(s, a, a.defaultDuration());
  ASSERT_EQ(back.size(), 3);
  for (int l = 0; l < 3; ++l)
    for (int b = 0; b < 2; ++b)
      EXPECT_LT(rotationDistance(back.keyPose(s, l).local[b], keys.keyPose(s, l).local[b]), 1e-12);
  EXPECT_NEAR(back.keys()[2].worldTranslation.y(), -1, 1e-12);
  // readKeyedClip: the folder or its pose.dmat, at the file's own times.
  for (const auto& path : {dir / "clip", dir / "clip" / "pose.dmat"}) {
    const KeyedClip read = readKeyedClip(Registry(), s, path);
    ASSERT_EQ(read.size(), 3);
    for (int l = 0; l < 3; ++l) {
      EXPECT_NEAR(read.keys()[static_cast<std::size_t>(l)].time, keys.keys()[static_cast<std::size_t>(l)].time, 1e-12);
      for (int b = 0; b < 2; ++b)
        EXPECT_LT(rotationDistance(read.keyPose(s, l).local[b], keys.keyPose(s, l).local[b]), 1e-12);
    }
  }
  EXPECT_THROW(readKeyedClip(Registry(), s, dir / "clip" / "walk.dmat"), Error);
  // A second clip without a moving root leaves no stale rootpos.dmat.
  writeKeyedClipFolder(dir / "clip", s, twoKeys());
  EXPECT_FALSE(std::filesystem::exists(dir / "clip" / "rootpos.dmat"));
  EXPECT_EQ(io::readDmat(dir / "clip" / "times.dmat").rows(), 2);
}

TEST(KeyedClip, ACharactersFolderIsRefused) {
  const Skeleton s = test::twoBoneChain();
  ScratchFolder dir("kcw");
  const auto weights = dir.write("W.dmat", "1 1\n0.5\n");
  EXPECT_THROW(writeKeyedClipFolder(dir.path(), s, twoKeys()), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "pose.dmat"));
  EXPECT_TRUE(std::filesystem::exists(weights));
}

TEST(BoneAngles, ReproduceTheRotation) {
  const Skeleton s = test::twoBoneChain();
  for (const BoneRotation& r :
       {BoneRotation{-30, 0, 0}, BoneRotation{170, -80, 120}, BoneRotation{0, 95, 0}, BoneRotation{-179, 10, -179}}) {
    const Eigen::Quaterniond q = boneRotation(s, 1, r);
    const BoneRotation angles = boneAngles(s, 1, q);
    EXPECT_LT(rotationDistance(boneRotation(s, 1, angles), q), 1e-12);
    for (double a : {angles.twist, angles.bend, angles.side}) EXPECT_TRUE(a > -180 && a <= 180) << a;
  }
  // A pure twist comes back as that twist (the decomposition with the smaller angles).
  const BoneRotation twist = boneAngles(s, 1, boneRotation(s, 1, {-30, 0, 0}));
  EXPECT_NEAR(twist.twist, -30, 1e-9);
  EXPECT_NEAR(twist.bend, 0, 1e-9);
  EXPECT_NEAR(twist.side, 0, 1e-9);
}
