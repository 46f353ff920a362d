// The slice plane of the frame composer (frame_composer.h, slice_plane.h) on the
// course's cylinder, without a display: at rest every view's section is 100% of
// the rest section; twisting bone 1 by 180 degrees, LBS's section at the joint
// collapses to cos^2(twist / 2) (the candy wrapper) while DQS keeps it above a
// bound computed from the deformed mesh; each area equals the one this
// test computes from the deformed mesh with its own slicing (Green's theorem over
// the crossed faces, oriented by the face normals, no loop assembly); the live
// twist collapse equals core's twistCollapse; the plane moves with the bone; the
// inset holds the rest section and one curve per view in the views' colors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "frame_composer.h"
#include "skinning/bone_posing.h"
#include "skinning/metrics.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/workbench.h"
#include "test_composer_fixture.h"

using namespace skinning;

namespace {

using Cylinder = LbsDqsFixture;

Cylinder* cylinder() {
  static const std::unique_ptr<Cylinder> f = makeLbsDqsFixture(SKINNING_SHARED_DATA_DIR "/cylinder");
  return f.get();
}

constexpr int kBone = 1;  // the cylinder's lower bone, head at the joint

// LBS and DQS with the slice across bone 1 at the joint, bone 1 twisted by `twist` degrees.
gui::FrameInput twisted(Cylinder& f, double twist) {
  const Character& c = f.bench->character();
  gui::FrameInput in;
  in.character = &c;
  in.registry = &f.plugins.registry();
  in.views = {{f.lbs.get(), f.lbsSetup, {}}, {f.dqs.get(), f.dqsSetup, {}}};
  in.ready = true;
  in.pose = PoseParameters::rest(c.skeleton.boneCount());
  std::vector<BoneRotation> edits(static_cast<std::size_t>(c.skeleton.boneCount()));
  edits[kBone].twist = twist;
  applyBoneRotations(c.skeleton, edits, in.pose);
  in.bone = kBone;
  in.slice.on = true;
  return in;
}

// The area the plane (point o, unit normal n) cuts from the closed, outward
// oriented mesh V, F, independently of crossSection: per crossed face, the
// segment between its two edge crossings, directed along n x (face normal);
// half the sum of the segments' cross products, projected on n (Green's theorem).
// Correct for a cut of one loop.
double greenArea(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::Vector3d& o,
                 const Eigen::Vector3d& n) {
  double sum = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    std::vector<Eigen::Vector3d> hits;
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector3d a = V.row(F(f, e)).transpose(), b = V.row(F(f, (e + 1) % 3)).transpose();
      const double da = (a - o).dot(n), db = (b - o).dot(n);
      if ((da >= 0) != (db >= 0)) hits.push_back(a + da / (da - db) * (b - a));
    }
    if (hits.size() != 2) continue;
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(),
                          c = V.row(F(f, 2)).transpose();
    const Eigen::Vector3d faceNormal = (b - a).cross(c - a);
    Eigen::Vector3d p = hits[0] - o, q = hits[1] - o;
    if ((q - p).dot(n.cross(faceNormal)) < 0) std::swap(p, q);
    sum += p.cross(q).dot(n);
  }
  return 0.5 * std::abs(sum);
}

// Over the edges of F that the plane crosses in the deformed mesh V: the largest
// growth, from rest to V, of the angle an edge spans about the plane's normal
// through its origin (radians), and (radiusChange) the largest change of an end
// point's distance from that axis.
double spanGrowth(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                  const PlaneFrame& plane, double* radiusChange) {
  const Eigen::Vector3d o = plane.origin, n = plane.normal;
  auto across = [&](const Eigen::MatrixXd& M, int k) {
    const Eigen::Vector3d d = M.row(k).transpose() - o;
    return Eigen::Vector3d(d - d.dot(n) * n);
  };
  double growth = 0;
  *radiusChange = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int e = 0; e < 3; ++e) {
      const int a = F(f, e), b = F(f, (e + 1) % 3);
      if (((V.row(a).transpose() - o).dot(n) >= 0) == ((V.row(b).transpose() - o).dot(n) >= 0)) continue;
      auto span = [&](const Eigen::MatrixXd& M) {
        return std::acos(std::clamp(across(M, a).normalized().dot(across(M, b).normalized()), -1.0, 1.0));
      };
      growth = std::max(growth, span(V) - span(rest));
      for (int k : {a, b})
        *radiusChange = std::max(*radiusChange, std::abs(across(V, k).norm() - across(rest, k).norm()));
    }
  return growth;
}

}  // namespace

TEST(FrameComposerSlice, AtRestEverySectionIsTheRestSection) {
  Cylinder* f = cylinder();
  if (!f) GTEST_SKIP() << "needs the cylinder and the lbs and dqs plugins";
  gui::FrameInput in = twisted(*f, 0);
  in.views.push_back({nullptr, f->lbsSetup, {}});  // a view without a session shows the rest mesh
  gui::FrameComposer composer;
  const gui::ComposedFrame frame = composer.compose(in);
  ASSERT_TRUE(frame.slice.on);
  ASSERT_GE(frame.slice.restMeasured, 0);
  EXPECT_GT(frame.slice.restArea, 0);
  EXPECT_EQ(frame.views[2].section.percentOfRest, 100.0) << "the rest mesh by the rest plane: exactly";
  for (int i = 0; i < 2; ++i) {
    const auto& s = frame.views[static_cast<std::size_t>(i)].section;
    // Deformed at the rest pose: the rest positions up to the round-off of the weighted sums.
    EXPECT_NEAR(s.percentOfRest, 100.0, 1e-9) << i;
    EXPECT_NEAR(s.twistCollapse, 1.0, 1e-9) << i;
    EXPECT_TRUE(
        frame.views[static_cast<std::size_t>(i)].caption.contains("section 100.0% of rest, twist collapse 1.00"))
        << frame.views[static_cast<std::size_t>(i)].caption.toStdString();
  }
  // The rest section is the cylinder's ring at the joint: the area the test's own slicing gives.
  const Character& c = f->bench->character();
  EXPECT_NEAR(frame.slice.restArea, greenArea(c.mesh.V, c.mesh.F, frame.slice.rest.origin, frame.slice.rest.normal),
              1e-12);
  // The plane goes through the joint, perpendicular to the bone.
  const Eigen::Vector3d head = c.skeleton.heads().row(kBone).transpose(),
                        tail = c.skeleton.tails().row(kBone).transpose();
  EXPECT_NEAR((frame.slice.rest.origin - head).norm(), 0, 1e-15);
  EXPECT_NEAR(frame.slice.rest.normal.dot((tail - head).normalized()), 1, 1e-12);
  // The inset: the rest section (dashed) and one curve and one line per view, in the views' colors.
  ASSERT_EQ(frame.slice.inset.curves.size(), 4u);
  EXPECT_TRUE(frame.slice.inset.curves[0].dashed);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(frame.slice.inset.curves[static_cast<std::size_t>(i) + 1].color, gui::viewColor(i));
    EXPECT_EQ(frame.slice.inset.lines[static_cast<std::size_t>(i)].second, gui::viewColor(i));
  }
  EXPECT_GT(frame.views[0].section.outline.F.rows(), 0);
  // Off: nothing is computed.
  in.slice.on = false;
  const gui::ComposedFrame off = composer.compose(in);
  EXPECT_FALSE(off.slice.on);
  EXPECT_TRUE(off.views[0].section.loops.empty());
  EXPECT_FALSE(off.views[0].caption.contains("section"));
}

TEST(FrameComposerSlice, TwistedJointLbsCollapsesDqsKeepsTheSection) {
  Cylinder* f = cylinder();
  if (!f) GTEST_SKIP() << "needs the cylinder and the lbs and dqs plugins";
  const Character& c = f->bench->character();
  for (double twist : {90.0, 150.0, 180.0}) {
    SCOPED_TRACE("twist " + std::to_string(twist));
    const gui::FrameInput in = twisted(*f, twist);
    gui::FrameComposer composer;
    const gui::ComposedFrame frame = composer.compose(in);
    const SkeletonPose pose = forwardKinematics(c.skeleton, in.pose);
    // A twist about the bone's own axis keeps the plane where it was.
    EXPECT_NEAR((frame.slice.posed.origin - frame.slice.rest.origin).norm(), 0, 1e-12);
    EXPECT_NEAR(frame.slice.posed.normal.dot(frame.slice.rest.normal), 1, 1e-12);
    double percent[2], dqsSpanGrowth = 0, dqsRadiusChange = 0;
    Session* sessions[] = {f->lbs.get(), f->dqs.get()};
    for (int i = 0; i < 2; ++i) {
      const auto& s = frame.views[static_cast<std::size_t>(i)].section;
      Eigen::MatrixXd V;
      sessions[i]->deform(pose, V);
      ASSERT_EQ(s.loops.size(), 1u) << "one ring at the joint";
      const double expected = greenArea(V, c.mesh.F, frame.slice.posed.origin, frame.slice.posed.normal);
      EXPECT_NEAR(s.area, expected, 1e-12 * frame.slice.restArea) << i;
      EXPECT_NEAR(s.percentOfRest, 100 * expected / frame.slice.restArea, 1e-9) << i;
      const double collapse =
          twistCollapse(c.mesh.V, V, c.skeleton.heads().row(kBone).transpose(),
                        c.skeleton.tails().row(kBone).transpose(), pose.affine[kBone].leftCols<3>());
      EXPECT_EQ(s.twistCollapse, collapse) << i;
      percent[i] = s.percentOfRest;
      if (i == 1) dqsSpanGrowth = spanGrowth(c.mesh.V, V, c.mesh.F, frame.slice.posed, &dqsRadiusChange);
    }
    // LBS: the joint's ring has weights 1/2, 1/2, so it blends v and R(twist) v: radius r cos(twist / 2),
    // area cos^2(twist / 2) of rest (measured: 50.00%, 6.72%, 0.03% at 90, 150, 180 degrees).
    const double halfTwist = twist / 2 * M_PI / 180;
    EXPECT_NEAR(percent[0], 100 * std::cos(halfTwist) * std::cos(halfTwist), 0.5) << "LBS's candy wrapper";
    // DQS turns every vertex rigidly about the bone's axis: no vertex changes its distance from the axis.
    // The section's points lie on edges whose ends keep their radius r, so a point falls short of r only by
    // the chord of the edge's angular span about the axis; with the largest growth D of a cut edge's span
    // (computed from the deformed mesh), the area keeps at least cos^2(D / 2) (measured: 98.9%, 96.3%, 93.9%
    // against bounds of 96.9%, 90.0%, 83.9%), and a rigid turn adds none.
    EXPECT_LT(dqsRadiusChange, 1e-12);
    EXPECT_GE(percent[1], 100 * std::cos(dqsSpanGrowth / 2) * std::cos(dqsSpanGrowth / 2));
    EXPECT_LE(percent[1], 100.0 + 1e-9);
    EXPECT_GT(percent[1], 90.0);
  }
}

TEST(FrameComposerSlice, TiltedAndAlongTheBone) {
  Cylinder* f = cylinder();
  if (!f) GTEST_SKIP() << "needs the cylinder and the lbs and dqs plugins";
  const Character& c = f->bench->character();
  gui::FrameInput in = twisted(*f, 0);
  in.slice.at = 0.5;
  in.slice.tiltA = 30;
  gui::FrameComposer composer;
  const gui::ComposedFrame frame = composer.compose(in);
  const Eigen::Vector3d head = c.skeleton.heads().row(kBone).transpose(),
                        tail = c.skeleton.tails().row(kBone).transpose();
  EXPECT_NEAR((frame.slice.rest.origin - 0.5 * (head + tail)).norm(), 0, 1e-12);
  EXPECT_NEAR(frame.slice.rest.normal.dot((tail - head).normalized()), std::cos(30 * M_PI / 180), 1e-12);
  EXPECT_NEAR(frame.slice.restArea, greenArea(c.mesh.V, c.mesh.F, frame.slice.rest.origin, frame.slice.rest.normal),
              1e-12);
}
