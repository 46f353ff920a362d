// What an imported character plays and how it is kept: the one rule that
// chooses a clip (chooseAnimation), clips played one after another
// (ClipSequence), course frames at their own key times (times.dmat,
// KeyframeClip) and the course layout that `skinning convert` writes, with its
// fold of weightless roots. Rigs are built here from node transforms, and every
// result is compared with the source clip evaluated directly.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core_test_util.h"
#include "deformer_fixtures.h"
#include "scratch_folder.h"
#include "skinning/course_layout.h"
#include "skinning/error.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"
#include "skinning/io/skeleton_io.h"
#include "skinning/node_animation.h"
#include "skinning/session.h"
#include "skinning/skin_import.h"

using namespace skinning;
using skinning::test::about;

namespace {

// A chain of nodes 0 -> 1 -> 2 -> 3, every node a joint: 0 and 1 are an
// armature's weightless helpers (rotated at rest), 2 a hip that translates and
// rotates, 3 a leg. The mesh: points along the hip and the leg, weighted on them.
struct Rig {
  NodeHierarchy nodes;
  std::vector<int> joints{0, 1, 2, 3};
  std::vector<Eigen::Matrix4d> inverseBind;
  Skeleton skeleton;
  Eigen::MatrixXd V, W;

  Rig() {
    nodes.parent = {-1, 0, 1, 2};
    nodes.names = {"Armature", "Helper", "Hip", "Leg"};
    nodes.rest.resize(4);
    nodes.rest[0].rotation = about(Eigen::Vector3d::UnitX(), -90);
    nodes.rest[1].rotation = about(Eigen::Vector3d::UnitZ(), 30);
    nodes.rest[1].translation = Eigen::Vector3d(0, 0.2, 0);
    nodes.rest[2].translation = Eigen::Vector3d(0, 1, 0);
    nodes.rest[3].translation = Eigen::Vector3d(0, 1, 0);
    std::vector<Eigen::Matrix4d> global(4);
    Eigen::MatrixXd heads(4, 3);
    std::vector<Eigen::Vector3d> axisY(4);
    for (int n = 0; n < 4; ++n) {
      global[n] = n > 0 ? Eigen::Matrix4d(global[n - 1] * nodes.rest[n].matrix()) : nodes.rest[n].matrix();
      inverseBind.push_back(global[n].inverse());
      heads.row(n) = global[n].topRightCorner<3, 1>().transpose();
      axisY[n] = global[n].block<3, 1>(0, 1).normalized();
    }
    V.resize(12, 3);
    W = Eigen::MatrixXd::Zero(12, 4);
    for (int i = 0; i < 12; ++i) {
      const double s = i / 11.0;  // from the hip's head to 2 units along its axis
      V.row(i) = (heads.row(2) + 2 * s * (heads.row(3) - heads.row(2)) + 0.1 * Eigen::RowVector3d(1, i % 2, 0));
      W(i, 2) = 1 - s;
      W(i, 3) = s;
    }
    skeleton = skeletonFromJoints(heads, axisY, joints, nodes.parent, V);
  }

  // Tracks: the hip translates and rotates (LINEAR); `helpers` animates node 1 too.
  std::shared_ptr<NodeAnimation> clip(bool helpers, const std::string& name = "walk",
                                      Interpolation interpolation = Interpolation::Linear) const {
    std::vector<NodeTracks> tracks(4);
    tracks[2].translation = {{0.0, 0.5, 1.25}, {{0, 1, 0}, {0.3, 1.2, 0.1}, {0.6, 1.0, -0.2}}, interpolation};
    tracks[2].rotation = {
        {0.0, 0.5, 1.25},
        {about(Eigen::Vector3d::UnitY(), 0), about(Eigen::Vector3d::UnitY(), 40), about(Eigen::Vector3d(1, 1, 0), 25)},
        interpolation};
    tracks[3].rotation = {
        {0.0, 1.0}, {about(Eigen::Vector3d::UnitX(), 0), about(Eigen::Vector3d::UnitX(), 60)}, interpolation};
    if (helpers)
      tracks[1].rotation = {
          {0.0, 1.25}, {about(Eigen::Vector3d::UnitZ(), 30), about(Eigen::Vector3d::UnitZ(), 70)}, interpolation};
    return std::make_shared<NodeAnimation>(nodes, joints, inverseBind, skeleton, tracks, name);
  }

  Character character(std::vector<std::shared_ptr<NodeAnimation>> clips) const {
    Character c;
    c.mesh.V = V;
    c.mesh.F = Eigen::MatrixXi(0, 3);
    c.skeleton = skeleton;
    c.weights = W;
    for (const auto& clip : clips) c.clips.push_back({clip->name(), clip});
    return c;
  }
};

double diagonal(const Eigen::MatrixXd& V) { return boundingBoxDiagonal(V); }

}  // namespace

TEST(ClipChoice, TheDefaultIsTheFirstClipWhenClipsShareAPropertyAndAllPlaysThemOneAfterAnother) {
  const Rig rig;
  auto walk = rig.clip(false, "walk"), run = rig.clip(true, "run");
  Character c = rig.character({walk, run});
  EXPECT_EQ(clipOverlap(c), "clips 0 and 1 both animate the translation of node 2 ('Hip')");
  chooseAnimation(c, "", "rig");
  EXPECT_EQ(c.animationChoice, "0");
  EXPECT_EQ(c.animation->clip(), walk.get());
  EXPECT_NE(animationDescription(c).find("clip 0 'walk' (1.25 s); the file has 2 clips"), std::string::npos)
      << animationDescription(c);
  chooseAnimation(c, "all", "rig");
  ASSERT_EQ(c.animationChoice, "all");
  const PoseClip& all = *c.animation->clip();
  EXPECT_DOUBLE_EQ(all.duration(), walk->duration() + run->duration());
  for (double t : {0.0, 0.3, 1.0, 1.25, 1.6, 2.5}) {
    const bool second = t >= walk->duration();
    const Eigen::MatrixXd expected = test::frameworkLbs(c, second ? *run : *walk, second ? t - 1.25 : t);
    EXPECT_LT((test::frameworkLbs(c, all, t) - expected).cwiseAbs().maxCoeff(), 1e-14) << "t = " << t;
  }
  // Keys of both clips on one timeline.
  const std::vector<double> keys = all.keyTimes();
  EXPECT_EQ(keys, (std::vector<double>{0.0, 0.5, 1.0, 1.25, 1.75, 2.25, 2.5}));
  EXPECT_THROW(chooseAnimation(c, "together", "rig"), Error);
  EXPECT_THROW(chooseAnimation(c, "2", "rig"), Error);
  EXPECT_THROW(chooseAnimation(c, "jump", "rig"), Error);
  chooseAnimation(c, "run", "rig");
  EXPECT_EQ(c.animationChoice, "1");
}

TEST(ClipChoice, ClipsOfDifferentNodesPlayAtOnceByDefault) {
  const Rig rig;
  std::vector<NodeTracks> hip(4), leg(4);
  hip[2].rotation = {{0.0, 1.0}, {about(Eigen::Vector3d::UnitY(), 0), about(Eigen::Vector3d::UnitY(), 50)}};
  leg[3].rotation = {{0.0, 2.0}, {about(Eigen::Vector3d::UnitX(), 0), about(Eigen::Vector3d::UnitX(), 80)}};
  auto a = std::make_shared<NodeAnimation>(rig.nodes, rig.joints, rig.inverseBind, rig.skeleton, hip, "hip");
  auto b = std::make_shared<NodeAnimation>(rig.nodes, rig.joints, rig.inverseBind, rig.skeleton, leg, "leg");
  Character c = rig.character({a, b});
  EXPECT_EQ(clipOverlap(c), "");
  chooseAnimation(c, "", "rig");
  EXPECT_EQ(c.animationChoice, "together");
  EXPECT_DOUBLE_EQ(c.animation->clip()->duration(), 2.0);
  // At once: the hip's pose from clip a, the leg's from clip b.
  const PoseParameters p = c.animation->clip()->at(0.5), pa = a->at(0.5), pb = b->at(0.5);
  EXPECT_LT(p.local[2].angularDistance(pa.local[2]), 1e-12);
  EXPECT_LT(p.local[3].angularDistance(pb.local[3]), 1e-12);
}

TEST(CourseKeyTimes, FramesPlayAtTheTimesOfTimesDmat) {
  const test::ScratchFolder dir("course_key_times");
  const Skeleton chain = test::twoBoneChain();
  Eigen::MatrixXd V(3, 3);
  V << 0, 0.1, 0, 1, 0.5, 0, 2, 0.1, 0;
  io::writeObj(dir / "rest.obj", V, Eigen::MatrixXi(Eigen::RowVector3i(0, 1, 2)));
  io::writeSkel(dir / "rest.skel", chain);
  const Eigen::Quaterniond q0 = about(Eigen::Vector3d::UnitZ(), 0), q1 = about(Eigen::Vector3d::UnitZ(), 90),
                           q2 = about(Eigen::Vector3d::UnitZ(), 30);
  Eigen::MatrixXd Q(6, 4);
  for (int l = 0; l < 3; ++l) {
    const Eigen::Quaterniond& q = l == 0 ? q0 : l == 1 ? q1 : q2;
    Q.row(2 * l) = quaternionToXYZW(q).transpose();
    Q.row(2 * l + 1) = quaternionToXYZW(q0).transpose();
  }
  io::writeDmat(dir / "pose.dmat", Q);
  io::writeDmat(dir / "times.dmat", Eigen::MatrixXd(Eigen::Vector3d(0.5, 0.75, 2.0)));  // shifted to 0, 0.25, 1.5
  Character c = Character::load(dir.path());
  ASSERT_TRUE(c.animation.has_value());
  ASSERT_NE(c.animation->clip(), nullptr);
  EXPECT_DOUBLE_EQ(c.animation->defaultDuration(), 1.5);
  EXPECT_EQ(c.animation->clip()->keyTimes(), (std::vector<double>{0.0, 0.25, 1.5}));
  // Between keys 1 and 2 (0.25 .. 1.5 s), a quarter of the way: SLERP at 1/4.
  const PoseParameters p = c.animation->sample(0.25 + 0.3125, 1.5);
  EXPECT_LT(p.local[0].angularDistance(slerpShortest(q1, q2, 0.25)), 1e-12);
  EXPECT_LT(c.animation->sample(0.25, 1.5).local[0].angularDistance(q1), 1e-12);
  // Played over 3 s instead, the same pose comes at twice the time.
  EXPECT_LT(c.animation->sample(2 * (0.25 + 0.3125), 3.0).local[0].angularDistance(p.local[0]), 1e-12);
  EXPECT_THROW(chooseAnimation(c, "0", dir.path().string()), Error);
  chooseAnimation(c, "all", dir.path().string());  // a course folder's frames are all it plays
  EXPECT_TRUE(c.animation.has_value());
  io::writeDmat(dir / "times.dmat", Eigen::MatrixXd(Eigen::Vector3d(0.0, 1.0, 1.0)));
  try {
    Character::load(dir.path());
    ADD_FAILURE() << "repeated key times must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("key 2 (1 s) is not after key 1 (1 s)"), std::string::npos) << e.what();
  }
}

// The hip translates under two weightless helper joints: the layout folds them
// into its root transform and replays the clip exactly, between keys too while
// the helpers hold still, and at the keys when they move.
TEST(CourseLayout, WeightlessRootsFoldIntoTheRootTransformAndTheMotionIsKept) {
  const Rig rig;
  for (const bool helpers : {false, true}) {
    SCOPED_TRACE(helpers ? "the helpers move" : "the helpers hold still");
    auto clip = rig.clip(helpers);
    Character c = rig.character({clip});
    chooseAnimation(c, "", "rig");
    const std::vector<double> keys = clip->keyTimes();
    const CourseLayout layout = courseLayout(c, keys);
    EXPECT_EQ(layout.keptBones, (std::vector<int>{2, 3}));
    EXPECT_EQ(layout.character.skeleton.boneCount(), 2);
    EXPECT_TRUE(layout.lostWhat.empty());
    EXPECT_LT(layout.lost, 1e-12);
    ASSERT_EQ(layout.times.rows(), static_cast<Eigen::Index>(keys.size()));
    const Character& folded = layout.character;
    const double d = diagonal(c.mesh.V);
    const double D = c.animation->defaultDuration();
    std::vector<double> times = keys;
    if (!helpers)
      for (double t : {0.1, 0.4, 0.77, 1.1}) times.push_back(t);
    for (double t : times) {
      const Eigen::MatrixXd source = test::frameworkLbs(c, *clip, t);
      const Eigen::MatrixXd course = test::denseAffineLbs(
          folded.mesh.V, *folded.weights, forwardKinematics(folded.skeleton, folded.animation->sample(t, D)));
      EXPECT_LT((course - source).rowwise().norm().maxCoeff(), 1e-12 * d) << "t = " << t;
    }
    // Without the fold the hip's translation is lost: the layout of the unfolded rig says so.
    Character unweighted = c;
    unweighted.weights->col(0).setConstant(1e-3);
    const CourseLayout kept = courseLayout(unweighted, keys);
    EXPECT_EQ(kept.keptBones.size(), 4u);
    EXPECT_EQ(kept.lostWhat.count("joints translate"), 1u);
    EXPECT_GT(kept.lost, 0.1);
  }
}
