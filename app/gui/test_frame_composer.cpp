// The viewer's per-frame work without widgets (frame_composer.h), on the default
// character: positions are Session::deform's at the pose, exactly; colors,
// legends and the skeleton drawing have their shapes; captions name the methods
// and follow the color mode; a deformer failing on a frame is reported once and
// not called again; the skeleton style and bone numbers of comparisons and bone
// modes; file parameters captioned by file name; the bone palette's contrast;
// the self-intersection flag of the volume readout. No display is needed:
// nothing here creates a widget.
#include <gtest/gtest.h>
#include <unistd.h>

#include <QRegularExpression>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <sstream>

#include "colors.h"
#include "csv_fields.h"
#include "frame_composer.h"
#include "references.h"
#include "skinning/bone_posing.h"
#include "skinning/error.h"
#include "skinning/io/obj.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/workbench.h"
#include "test_composer_fixture.h"
#include "value_export.h"

// Readable QStrings in failure messages.
void PrintTo(const QString& s, std::ostream* os) { *os << '"' << s.toStdString() << '"'; }

using namespace skinning;

namespace {

using Fixture = LbsDqsFixture;

Fixture* fixture() {
  static const std::unique_ptr<Fixture> f =
      makeLbsDqsFixture(SKINNING_SOURCE_DATA_DIR "/default", SKINNING_FAULTY_PLUGIN_DIR, "faulty");
  return f.get();
}

const Character& character(Fixture& f) { return f.bench->character(); }

// Two views (lbs, dqs) at 60% of the animation.
gui::FrameInput twoViews(Fixture& f, gui::ColorMode mode) {
  const Character& c = character(f);
  gui::FrameInput in;
  in.character = &c;
  in.registry = &f.plugins.registry();
  in.views = {{f.lbs.get(), f.lbsSetup, {}, {}}, {f.dqs.get(), f.dqsSetup, {}, {}}};
  in.ready = true;
  in.duration = c.animation->defaultDuration();
  in.time = 0.6 * in.duration;
  in.pose = c.animation->sample(in.time, in.duration);
  in.mode = mode;
  in.bone = 1;
  return in;
}

}  // namespace

TEST(FrameComposer, PositionsAreSessionDeformAtThePoseAndColorsHaveOneRowPerVertex) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  const Character& c = character(*f);
  const gui::FrameInput in = twoViews(*f, gui::ColorMode::Difference);
  gui::FrameComposer composer;
  const gui::ComposedFrame frame = composer.compose(in);
  ASSERT_EQ(frame.views.size(), 2u);
  Session* sessions[] = {f->lbs.get(), f->dqs.get()};
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE("view " + std::to_string(i + 1));
    const gui::ComposedView& v = frame.views[static_cast<std::size_t>(i)];
    Eigen::MatrixXd expected;
    sessions[i]->deform(in.pose, expected);
    EXPECT_TRUE(v.deformed);
    EXPECT_TRUE(v.shown);
    ASSERT_EQ(v.V.rows(), c.mesh.V.rows());
    EXPECT_TRUE(v.V == expected) << "the positions are Session::deform's, exactly";
    EXPECT_EQ(v.coloring.colors.rows(), c.mesh.V.rows());
    EXPECT_EQ(v.coloring.colors.cols(), 3);
    EXPECT_FALSE(v.coloring.legend.empty());
    EXPECT_TRUE(v.newFrameError.isEmpty());
    EXPECT_EQ(v.captionColor, QColor(Qt::black));
    EXPECT_GE(v.deformMilliseconds, 0.0);
  }
  // Difference to view 1: zero for view 1, and DQS differs from LBS at this pose.
  EXPECT_EQ(frame.views[0].coloring.max, 0.0);
  EXPECT_GT(frame.views[1].coloring.max, 0.0);
  EXPECT_GT(frame.views[1].coloring.max, frame.views[1].coloring.rms);
  // The captions name the methods, the time and the readout.
  const QString& first = frame.views[0].caption;
  const QString& second = frame.views[1].caption;
  EXPECT_TRUE(first.startsWith("view 1: lbs\n")) << first.toStdString();
  EXPECT_TRUE(second.startsWith("view 2: dqs\n")) << second.toStdString();
  const QString methods = QString("file handles, harmonic weights   t = %1 s").arg(in.time, 0, 'f', 2);
  EXPECT_TRUE(first.contains(methods)) << first.toStdString();
  EXPECT_TRUE(second.contains(methods)) << second.toStdString();
  EXPECT_TRUE(second.endsWith("\n" + frame.views[1].coloring.readout)) << second.toStdString();
  EXPECT_FALSE(frame.views[1].coloring.readout.isEmpty());
  // The skeleton: one colored triangle mesh at the pose; no rest skeleton, every view has its result.
  EXPECT_GT(frame.skeleton.V.rows(), 0);
  EXPECT_GT(frame.skeleton.F.rows(), 0);
  EXPECT_EQ(frame.skeletonColors.rows(), frame.skeleton.V.rows());
  EXPECT_LT(frame.skeleton.F.maxCoeff(), frame.skeleton.V.rows());
  EXPECT_EQ(frame.restSkeleton.V.rows(), 0);
  EXPECT_GE(frame.timing.deform, 0.0);
  EXPECT_GE(frame.timing.color, 0.0);
  // The same input gives the same frame.
  const gui::ComposedFrame again = composer.compose(in);
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(again.views[static_cast<std::size_t>(i)].V == frame.views[static_cast<std::size_t>(i)].V);
    EXPECT_EQ(again.views[static_cast<std::size_t>(i)].caption, frame.views[static_cast<std::size_t>(i)].caption);
  }
}

TEST(FrameComposer, CaptionsFollowTheColorModeTheSetUpAndTheOverlay) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  gui::FrameComposer composer;
  gui::FrameInput in = twoViews(*f, gui::ColorMode::Handles);
  const QString at = QString("   t = %1 s").arg(in.time, 0, 'f', 2);
  // The caption of view i: what it shows, then its readout line (if any).
  auto caption = [&](int i, const QString& expected) {
    const gui::ComposedView v = composer.compose(in).views[static_cast<std::size_t>(i)];
    EXPECT_EQ(v.caption, v.coloring.readout.isEmpty() ? expected : expected + "\n" + v.coloring.readout);
    return v.coloring.readout;
  };
  EXPECT_TRUE(caption(0, "view 1: file handles" + at).contains("handle vertices"));
  in.mode = gui::ColorMode::Weights;
  caption(1, "view 2: harmonic weights, file handles" + at);
  in.atRest = true;
  caption(1, "view 2: harmonic weights, file handles");
  in.busy = true;  // a set-up runs: the previous result is shown, marked stale
  caption(1, "[updating: the methods are being set up]\nview 2: harmonic weights, file handles");
  in.busy = false;
  in.mode = gui::ColorMode::Shading;
  in.overlay = true;
  const gui::ComposedFrame overlay = composer.compose(in);
  EXPECT_TRUE(overlay.overlay);
  EXPECT_TRUE(overlay.views[0].shown);
  EXPECT_FALSE(overlay.views[1].shown);
  EXPECT_TRUE(overlay.views[0].caption.startsWith("view 1: lbs  +  view 2: dqs (orange, translucent)\n"))
      << overlay.views[0].caption.toStdString();
  in.overlay = false;
  in.showMesh = false;
  EXPECT_EQ(composer.compose(in).views[0].caption,
            QString("skeleton   t = %1 s of %2 s").arg(in.time, 0, 'f', 2).arg(in.duration, 0, 'g', 3));
  in.showMesh = true;
  in.showSkeleton = false;
  EXPECT_EQ(composer.compose(in).skeleton.V.rows(), 0);

  // Not set up: the rest mesh (no positions), the rest skeleton, and what is happening.
  in.showSkeleton = true;
  in.ready = false;
  in.views = {{nullptr, f->lbsSetup, {}, {}}};
  in.busy = true;
  gui::ComposedFrame waiting = composer.compose(in);
  EXPECT_FALSE(waiting.views[0].deformed);
  EXPECT_EQ(waiting.views[0].V.rows(), 0);
  EXPECT_EQ(waiting.views[0].coloring.colors.rows(), character(*f).mesh.V.rows());
  EXPECT_GT(waiting.restSkeleton.V.rows(), 0);
  EXPECT_EQ(waiting.views[0].caption, "view 1: computing handles, weights and binding...");
  in.busy = false;
  in.setupError = "weight solver 'x' failed";
  waiting = composer.compose(in);
  EXPECT_EQ(waiting.views[0].caption,
            "set-up failed: weight solver 'x' failed\nChange a method or a parameter to retry.");
  EXPECT_EQ(waiting.views[0].captionColor, QColor(Qt::red));
  in.setupError.clear();
  EXPECT_TRUE(composer.compose(in).views[0].caption.isEmpty());
}

TEST(FrameComposer, ADeformerFailingOnAFrameIsReportedOnceAndNotCalledAgain) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  const skinning::MethodSet setup = f->bench->resolve({{}, {}, {"faulty", {"fault=nan", "stage=deform"}}});
  std::unique_ptr<Session> faulty = f->bench->session(setup);
  gui::FrameComposer composer;
  gui::FrameInput in = twoViews(*f, gui::ColorMode::Shading);
  in.views.front() = {faulty.get(), setup, {}, {}};
  const gui::ComposedFrame first = composer.compose(in);
  const gui::ComposedView& failed = first.views[0];
  EXPECT_FALSE(failed.deformed);
  EXPECT_EQ(failed.V.rows(), 0);
  EXPECT_TRUE(failed.newFrameError.contains("faulty")) << failed.newFrameError.toStdString();
  EXPECT_EQ(failed.captionColor, QColor(Qt::red));
  EXPECT_TRUE(failed.caption.startsWith("view 1: faulty (fault=nan, stage=deform)\ndeformation failed: " +
                                        failed.newFrameError))
      << failed.caption.toStdString();
  EXPECT_GT(first.restSkeleton.V.rows(), 0) << "the failed view shows the rest pose";
  EXPECT_TRUE(first.views[1].deformed) << "the other view keeps its result";
  // The window keeps the error; the next frame does not deform that view again.
  in.views.front().frameError = failed.newFrameError;
  const gui::ComposedFrame second = composer.compose(in);
  EXPECT_TRUE(second.views[0].newFrameError.isEmpty());
  EXPECT_EQ(second.views[0].caption, failed.caption);
  EXPECT_EQ(second.views[0].deformMilliseconds, 0.0);
}

TEST(FrameComposer, MethodLabelsNameTheParametersThatDifferFromTheDefaults) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  const Registry& r = f->plugins.registry();
  EXPECT_EQ(gui::methodLabel(r, "deformer", {"faulty", {"fault=error", "stage=deform"}}), "faulty (stage=deform)");
  EXPECT_EQ(gui::methodLabel(r, "deformer", {"lbs", {}}), "lbs");
  EXPECT_EQ(gui::methodLabel(r, "deformer", {"no-such", {"a=1"}}), "no-such");
}

TEST(FrameComposer, FileParametersAreCaptionedByTheirFileNameOnly) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  const Registry& r = f->plugins.registry();
  if (!r.handleSelectors.find("file")) GTEST_SKIP() << "needs the file handle selector";
  const QString label = gui::methodLabel(r, "handles", {"file", {"path=/tmp/tmp.Ab12/handles.dmat"}});
  EXPECT_EQ(label, "file (path=handles.dmat)");
  EXPECT_EQ(gui::displayName("/work/shared/data/hand/"), "hand");
  EXPECT_EQ(gui::displayName("/work/shared/data/hand"), "hand");
  EXPECT_EQ(gui::displayName("model.glb"), "model.glb");
  EXPECT_EQ(gui::withoutPaths("/tmp/tmp.Ab12/handles.dmat: cannot read (see /work/x/)"),
            "handles.dmat: cannot read (see x)");
  EXPECT_EQ(gui::withoutPaths("loaded ~/data/hand, max |l/l0 - 1| = 2 / 3"), "loaded hand, max |l/l0 - 1| = 2 / 3");
}

namespace {

// CIE Lab of an sRGB color in [0, 1] (D65 white).
Eigen::Vector3d srgbToLab(const Eigen::RowVector3d& rgb) {
  auto linear = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
  const double r = linear(rgb(0)), g = linear(rgb(1)), b = linear(rgb(2));
  const double x = (0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / 0.95047;
  const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
  const double z = (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / 1.08883;
  auto f = [](double t) { return t > 216.0 / 24389.0 ? std::cbrt(t) : (24389.0 / 27.0 * t + 16.0) / 116.0; };
  return {116 * f(y) - 16, 500 * (f(x) - f(y)), 200 * (f(y) - f(z))};
}

}  // namespace

// Any two of the first 32 bone colors are told apart (CIE76 delta E >= 15), and
// later bones still get colors unlike the bone 32 before them.
TEST(BoneColors, TheFirst32BonesArePairwiseDistinguishable) {
  // The conversion itself: white, black and sRGB red.
  EXPECT_NEAR(srgbToLab({1, 1, 1})(0), 100.0, 1e-3);
  EXPECT_NEAR(srgbToLab({0, 0, 0})(0), 0.0, 1e-9);
  EXPECT_NEAR((srgbToLab({1, 0, 0}) - Eigen::Vector3d(53.24, 80.09, 67.20)).norm(), 0.0, 0.1);
  double closest = 1e300;
  int a = -1, b = -1;
  for (int i = 0; i < 32; ++i)
    for (int j = i + 1; j < 32; ++j)
      if (const double d = (srgbToLab(gui::boneColor(i)) - srgbToLab(gui::boneColor(j))).norm(); d < closest)
        closest = d, a = i, b = j;
  EXPECT_GE(closest, 15.0) << "bones " << a << " and " << b;
  for (int k = 32; k < 96; ++k) {
    const Eigen::RowVector3d c = gui::boneColor(k);
    EXPECT_TRUE((c.array() >= 0).all() && (c.array() <= 1).all()) << k;
    EXPECT_GE((srgbToLab(c) - srgbToLab(gui::boneColor(k - 32))).norm(), 10.0) << k;
  }
}

// In comparisons the skeleton is thin and translucent; the bone modes number the bones.
TEST(FrameComposer, ComparisonsDrawTheSkeletonThinAndBoneModesNumberTheBones) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  gui::FrameComposer composer;
  gui::FrameInput in = twoViews(*f, gui::ColorMode::Difference);
  const gui::ComposedFrame thin = composer.compose(in);
  EXPECT_LT(thin.skeletonAlpha, 0.5f);
  EXPECT_TRUE(thin.boneLabels.empty());
  in.skeletonStyle = "full";
  const gui::ComposedFrame full = composer.compose(in);
  EXPECT_EQ(full.skeletonAlpha, 1.0f);
  auto extent = [](const Mesh& m) { return (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm(); };
  // The same bones, a smaller radius: the drawing's box shrinks by about the radius.
  EXPECT_LT(extent(thin.skeleton), extent(full.skeleton));
  EXPECT_TRUE(gui::thinSkeleton("auto", gui::ColorMode::Shading, 2));
  EXPECT_FALSE(gui::thinSkeleton("auto", gui::ColorMode::Shading, 1));
  EXPECT_TRUE(gui::thinSkeleton("auto", gui::ColorMode::Difference, 1));
  EXPECT_FALSE(gui::thinSkeleton("full", gui::ColorMode::Difference, 2));
  EXPECT_TRUE(gui::thinSkeleton("thin", gui::ColorMode::Shading, 1));

  in = twoViews(*f, gui::ColorMode::Handles);
  in.views.resize(1);
  const gui::ComposedFrame handles = composer.compose(in);
  EXPECT_EQ(handles.skeletonAlpha, 1.0f);
  const int K = character(*f).skeleton.boneCount();
  ASSERT_EQ(static_cast<int>(handles.boneLabels.size()), K);
  for (int k = 0; k < K; ++k) {
    EXPECT_EQ(handles.boneLabels[static_cast<std::size_t>(k)].text, QString::number(k));
    EXPECT_EQ(handles.boneLabels[static_cast<std::size_t>(k)].color, gui::toQColor(gui::boneColor(k)));
  }
  in.boneLabels = "off";
  EXPECT_TRUE(composer.compose(in).boneLabels.empty());
  EXPECT_TRUE(gui::showsBoneLabels("auto", gui::ColorMode::Bones));
  EXPECT_FALSE(gui::showsBoneLabels("auto", gui::ColorMode::Weights));
  EXPECT_TRUE(gui::showsBoneLabels("on", gui::ColorMode::Weights));
}

// The cylinder with bone 1 twisted: at 180 degrees LBS collapses the middle and
// passes through itself (99 faces with the default file handles and harmonic
// weights), at 90 degrees neither LBS nor DQS does. The volume readout says so,
// for still frames (checkSelfIntersections) only. (DQS, too, intersects itself
// from about 120 degrees here: 39 faces at 180.)
TEST(FrameComposer, TheVolumeReadoutFlagsASelfIntersectingPose) {
  const std::string dir = SKINNING_SHARED_DATA_DIR "/cylinder";
  if (!std::filesystem::exists(dir + "/rest.obj")) GTEST_SKIP() << "needs " << dir;
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  const Registry& r = f->plugins.registry();
  const auto bench = Workbench::create(r, std::make_shared<const Character>(loadCharacter(r, dir)));
  const Character& c = bench->character();
  const MethodSet lbsSetup = bench->resolve({{}, {}, {"lbs", {}}}), dqsSetup = bench->resolve({{}, {}, {"dqs", {}}});
  const std::unique_ptr<Session> lbs = bench->session(lbsSetup), dqs = bench->session(dqsSetup);
  gui::FrameInput in;
  in.character = &c;
  in.registry = &r;
  in.views = {{lbs.get(), lbsSetup, {}, {}}, {dqs.get(), dqsSetup, {}, {}}};
  in.ready = true;
  in.atRest = true;
  in.mode = gui::ColorMode::Area;
  auto twisted = [&](double degrees) {
    std::vector<BoneRotation> rotations(static_cast<std::size_t>(c.skeleton.boneCount()));
    rotations[1].twist = degrees;
    PoseParameters pose = PoseParameters::rest(c.skeleton.boneCount());
    applyBoneRotations(c.skeleton, rotations, pose);
    return pose;
  };
  const QRegularExpression flag(
      "volume [0-9.]+% of rest \\(self-intersecting: [1-9][0-9]* faces; the volume of a self-intersecting surface "
      "is not meaningful\\)");
  gui::FrameComposer composer;
  in.checkSelfIntersections = true;
  in.pose = twisted(180);
  const QString full = composer.compose(in).views[0].caption;
  EXPECT_TRUE(full.contains(flag)) << full.toStdString();
  in.pose = twisted(90);
  for (const gui::ComposedView& v : composer.compose(in).views) {
    EXPECT_TRUE(v.caption.contains("volume ")) << v.caption.toStdString();
    EXPECT_FALSE(v.caption.contains("self-intersecting")) << v.caption.toStdString();
  }
  in.pose = twisted(180);
  in.checkSelfIntersections = false;  // playback: not tested
  EXPECT_FALSE(composer.compose(in).views[0].caption.contains("self-intersecting"));
}

// ---------------------------------------------------------------------------
// References per view, signed deviation, weight differences, values out (issue 25)

namespace {

// The rest pose with bone `bone` twisted by `degrees` (what the window's twist slider does).
PoseParameters twistedPose(const Character& c, int bone, double degrees) {
  std::vector<BoneRotation> rotations(static_cast<std::size_t>(c.skeleton.boneCount()));
  rotations[static_cast<std::size_t>(bone)].twist = degrees;
  PoseParameters p = PoseParameters::rest(c.skeleton.boneCount());
  applyBoneRotations(c.skeleton, rotations, p);
  return p;
}

// Unit area-weighted vertex normals, written here again (not mesh.h's) for the expectations.
Eigen::MatrixXd normalsOf(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += cross.transpose();
  }
  for (Eigen::Index i = 0; i < N.rows(); ++i)
    if (N.row(i).norm() > 0) N.row(i).normalize();
  return N;
}

std::filesystem::path scratchFolder(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("skinning_test_composer_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

// DQS against LBS at a 150 degree twist of bone 1: at the joint ring (vertices
// weighted about half to bone 1 and half to its parent) LBS collapses towards
// the axis and DQS keeps the radius, so DQS vs LBS is outward (positive) there
// and LBS vs DQS inward (negative); the values are (V - R) . n_R with the
// normals computed here.
TEST(FrameComposer, SignedDeviationOfDqsAgainstLbsAtATwistHasTheExpectedSigns) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  const Character& c = character(*f);
  gui::FrameInput in = twoViews(*f, gui::ColorMode::Signed);
  in.pose = twistedPose(c, 1, 150);
  in.views[0].reference = "view 2";
  in.views[1].reference = "view 1";
  gui::FrameComposer composer;
  const gui::ComposedFrame frame = composer.compose(in);
  Eigen::MatrixXd lbs, dqs;
  f->lbs->deform(in.pose, lbs);
  f->dqs->deform(in.pose, dqs);
  const Eigen::MatrixXd nLbs = normalsOf(lbs, c.mesh.F), nDqs = normalsOf(dqs, c.mesh.F);
  const Eigen::VectorXd& lbsVsDqs = frame.views[0].coloring.values;
  const Eigen::VectorXd& dqsVsLbs = frame.views[1].coloring.values;
  ASSERT_EQ(lbsVsDqs.size(), c.mesh.V.rows());
  ASSERT_EQ(dqsVsLbs.size(), c.mesh.V.rows());
  EXPECT_EQ(frame.views[1].coloring.valueName, "signed_deviation");
  const Eigen::MatrixXd& W = f->lbs->weights();
  const int parent = c.skeleton.parent(1);
  ASSERT_GE(parent, 0);
  int ring = 0;
  for (Eigen::Index i = 0; i < lbsVsDqs.size(); ++i) {
    EXPECT_NEAR(dqsVsLbs(i), (dqs.row(i) - lbs.row(i)).dot(nLbs.row(i)), 1e-12) << i;
    EXPECT_NEAR(lbsVsDqs(i), (lbs.row(i) - dqs.row(i)).dot(nDqs.row(i)), 1e-12) << i;
    if (std::abs(W(i, 1) - 0.5) < 0.1 && W(i, 1) + W(i, parent) > 0.95) {
      ++ring;
      EXPECT_GT(dqsVsLbs(i), 0.0) << "DQS outward of LBS's collapse at joint vertex " << i;
      EXPECT_LT(lbsVsDqs(i), 0.0) << "LBS inward of DQS at joint vertex " << i;
    }
  }
  EXPECT_GT(ring, 10) << "the joint ring has vertices";
  // The shared, symmetric range and the readout.
  const double r = std::max(lbsVsDqs.cwiseAbs().maxCoeff(), dqsVsLbs.cwiseAbs().maxCoeff());
  EXPECT_EQ(frame.views[1].coloring.legend.hi, r);
  EXPECT_EQ(frame.views[1].coloring.legend.lo, -r);
  EXPECT_EQ(frame.views[1].coloring.mostOutward, dqsVsLbs.maxCoeff());
  EXPECT_TRUE(frame.views[1].coloring.readout.startsWith("vs view 1: most inward"))
      << frame.views[1].coloring.readout.toStdString();
  // Colors: the diverging ramp at (value - lo) / (hi - lo).
  for (Eigen::Index i = 0; i < dqsVsLbs.size(); i += 97)
    EXPECT_LT((frame.views[1].coloring.colors.row(i) - gui::divergingColor(0.5 + 0.5 * dqsVsLbs(i) / r)).norm(), 1e-12);
}

// Two views with the same methods give the same positions: view 3 against view 2 is exactly zero
// (distance and signed), and white in the signed mode.
TEST(FrameComposer, AViewAgainstAnotherWithTheSameMethodsIsExactlyZero) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  std::unique_ptr<Session> again = f->bench->session(f->dqsSetup);
  for (const gui::ColorMode mode : {gui::ColorMode::Difference, gui::ColorMode::Signed}) {
    gui::FrameInput in = twoViews(*f, mode);
    in.views.push_back({again.get(), f->dqsSetup, {}, "view 2"});
    in.views[1].reference = "rest";
    const gui::ComposedFrame frame = gui::FrameComposer().compose(in);
    const gui::ViewColoring& third = frame.views[2].coloring;
    ASSERT_EQ(third.values.size(), character(*f).mesh.V.rows());
    EXPECT_EQ(third.values.cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(third.referenceName, "view 2");
    EXPECT_GT(frame.views[1].coloring.values.cwiseAbs().maxCoeff(), 0.0) << "view 2 vs rest moved";
    if (mode == gui::ColorMode::Signed) {
      // The diverging ramp's middle: (near) white, a gray without hue.
      const Eigen::RowVector3d middle = gui::divergingColor(0.5);
      EXPECT_GT(middle.minCoeff(), 0.9);
      EXPECT_LT(middle.maxCoeff() - middle.minCoeff(), 0.01);
      for (Eigen::Index i = 0; i < third.colors.rows(); ++i)
        ASSERT_EQ(third.colors.row(i), middle) << "white at zero, vertex " << i;
    }
  }
}

// example N: the distance to the character's example shape N, per vertex.
TEST(FrameComposer, AnExampleReferenceGivesTheDistanceToTheExampleShape) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  const Character& c = character(*f);
  ASSERT_GE(c.examples.size(), 3u);
  gui::FrameInput in = twoViews(*f, gui::ColorMode::Difference);
  in.views[0].reference = "example 2";
  in.views[1].reference = "example 9";  // out of range: refused in the readout
  const gui::ComposedFrame frame = gui::FrameComposer().compose(in);
  Eigen::MatrixXd V;
  f->lbs->deform(in.pose, V);
  const Eigen::VectorXd& d = frame.views[0].coloring.values;
  ASSERT_EQ(d.size(), V.rows());
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    const double dx = V(i, 0) - c.examples[2].V(i, 0), dy = V(i, 1) - c.examples[2].V(i, 1),
                 dz = V(i, 2) - c.examples[2].V(i, 2);
    EXPECT_NEAR(d(i), std::sqrt(dx * dx + dy * dy + dz * dz), 1e-15) << i;
  }
  EXPECT_TRUE(frame.views[0].coloring.readout.startsWith("vs example 2"))
      << frame.views[0].coloring.readout.toStdString();
  EXPECT_EQ(frame.views[1].coloring.values.size(), 0);
  EXPECT_TRUE(frame.views[1].coloring.readout.contains("example 9 does not exist"))
      << frame.views[1].coloring.readout.toStdString();
}

// A truth sequence of L OBJ frames: at t = k / (L - 1) * D the reference is frame k;
// a frame with the wrong vertex count is refused, naming the file.
TEST(FrameComposer, TheTruthSequenceAtFrameKIsTheDistanceToThatObj) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  const Character& c = character(*f);
  const auto dir = scratchFolder("sequence");
  const int L = 4;
  std::vector<Eigen::MatrixXd> written;
  for (int k = 0; k < L; ++k) {
    written.push_back(c.mesh.V.rowwise() + Eigen::RowVector3d(0.01 * k, -0.02 * k, 0.005 * k * k));
    io::writeObj(dir / ("frame_" + std::to_string(k) + ".obj"), written.back(), c.mesh.F);
  }
  const std::vector<Eigen::MatrixXd> frames =
      gui::readTruthSequence(QString::fromStdString(dir.string()), c.mesh.V.rows());
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(L));
  gui::FrameInput in = twoViews(*f, gui::ColorMode::Difference);
  in.truthSequence = &frames;
  in.truthSequenceName = "sequence";
  in.views[0].reference = "sequence";
  for (const int k : {0, 2, 3}) {
    SCOPED_TRACE(k);
    in.time = in.duration * k / (L - 1);
    in.pose = c.animation->sample(in.time, in.duration);
    const gui::ComposedFrame frame = gui::FrameComposer().compose(in);
    Eigen::MatrixXd V;
    f->lbs->deform(in.pose, V);
    const Eigen::VectorXd& d = frame.views[0].coloring.values;
    ASSERT_EQ(d.size(), V.rows());
    for (Eigen::Index i = 0; i < d.size(); i += 13)
      EXPECT_NEAR(d(i), (V.row(i) - written[static_cast<std::size_t>(k)].row(i)).norm(), 1e-9) << i;
    EXPECT_TRUE(frame.views[0].coloring.readout.startsWith(QString("vs sequence frame %1").arg(k)));
  }
  EXPECT_EQ(gui::sequenceFrameAt(0.49, 1.0, 3), 1);
  EXPECT_EQ(gui::sequenceFrameAt(0.24, 1.0, 3), 0);
  io::writeObj(dir / "frame_9.obj", c.mesh.V.topRows(10), Eigen::MatrixXi(0, 3));
  try {
    gui::readTruthSequence(QString::fromStdString(dir.string()), c.mesh.V.rows());
    ADD_FAILURE() << "a frame with 10 vertices is refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame_9.obj"), std::string::npos) << e.what();
  }
}

// Weight differences between a view and its reference view, per bone and over all bones;
// refused (in the readout) against a reference that is not a view.
TEST(FrameComposer, WeightDifferenceIsTheAbsoluteDifferenceOfTheViewsWeights) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  if (!f->plugins.registry().weightSolvers.find("biharmonic")) GTEST_SKIP() << "needs the biharmonic solver";
  const MethodSet other = f->bench->resolve({{}, {"biharmonic", {}}, {"lbs", {}}});
  std::unique_ptr<Session> biharmonic = f->bench->session(other);
  const Eigen::MatrixXd& A = f->lbs->weights();
  const Eigen::MatrixXd& B = biharmonic->weights();
  ASSERT_EQ(A.cols(), B.cols());
  gui::FrameInput in = twoViews(*f, gui::ColorMode::WeightDifference);
  in.views[1] = {biharmonic.get(), other, {}, "view 1"};
  in.views[0].reference = "rest";
  in.bone = 2;
  gui::ComposedFrame frame = gui::FrameComposer().compose(in);
  const Eigen::VectorXd& one = frame.views[1].coloring.values;
  ASSERT_EQ(one.size(), A.rows());
  for (Eigen::Index i = 0; i < A.rows(); ++i) EXPECT_EQ(one(i), std::abs(B(i, 2) - A(i, 2))) << i;
  EXPECT_GT(one.maxCoeff(), 0.0) << "harmonic and biharmonic weights differ";
  EXPECT_EQ(frame.views[1].coloring.legend.lo, 0.0);
  EXPECT_EQ(frame.views[1].coloring.legend.hi, 1.0);
  EXPECT_EQ(frame.views[0].coloring.values.size(), 0);
  EXPECT_TRUE(frame.views[0].coloring.readout.contains("refused")) << frame.views[0].coloring.readout.toStdString();
  EXPECT_TRUE(frame.views[0].caption.contains("refused")) << frame.views[0].caption.toStdString();

  in.mode = gui::ColorMode::WeightDifferenceAll;
  frame = gui::FrameComposer().compose(in);
  const Eigen::VectorXd& all = frame.views[1].coloring.values;
  ASSERT_EQ(all.size(), A.rows());
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    double sum = 0;
    for (Eigen::Index k = 0; k < A.cols(); ++k) sum += std::abs(A(i, k) - B(i, k));
    EXPECT_NEAR(all(i), 0.5 * sum, 1e-15) << i;
    EXPECT_LE(all(i), 1.0 + 1e-12);
  }
}

// The exported CSV and PLY files parse back to exactly the values the colors show,
// and the PLY's positions and faces are the view's deformed mesh.
TEST(FrameComposer, ExportedValuesParseBackToTheColorValues) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  const Character& c = character(*f);
  gui::FrameInput in = twoViews(*f, gui::ColorMode::Signed);
  in.views[0].reference = "rest";
  const gui::ComposedFrame frame = gui::FrameComposer().compose(in);
  std::vector<gui::ViewValues> views;
  for (int i = 0; i < 2; ++i)
    views.push_back({QString("view %1: method %1").arg(i + 1), &frame.views[static_cast<std::size_t>(i)].coloring,
                     &frame.views[static_cast<std::size_t>(i)].V});
  const auto dir = scratchFolder("values");
  const auto csv = gui::writeViewValues(dir / "values.csv", in.mode, views, c.mesh.F);
  ASSERT_EQ(csv.size(), 1u);
  {
    std::ifstream file(csv.front());
    std::string line;
    while (std::getline(file, line) && line.rfind("#", 0) == 0) {
    }
    EXPECT_EQ(line, "vertex,view 1: method 1 vs rest (mesh units),view 2: method 2 vs view 1 (mesh units)");
    for (Eigen::Index i = 0; i < c.mesh.V.rows(); ++i) {
      ASSERT_TRUE(std::getline(file, line));
      const std::vector<std::string> row = test::csvFields(line);
      ASSERT_EQ(row.size(), 3u);
      ASSERT_EQ(std::stoll(row[0]), i);
      ASSERT_EQ(std::stod(row[1]), frame.views[0].coloring.values(i)) << i;
      ASSERT_EQ(std::stod(row[2]), frame.views[1].coloring.values(i)) << i;
    }
  }
  const auto ply = gui::writeViewValues(dir / "values.ply", in.mode, views, c.mesh.F);
  ASSERT_EQ(ply.size(), 2u);
  for (int v = 0; v < 2; ++v) {
    SCOPED_TRACE(v);
    EXPECT_EQ(ply[static_cast<std::size_t>(v)], dir / ("values_view" + std::to_string(v + 1) + ".ply"));
    std::ifstream file(ply[static_cast<std::size_t>(v)]);
    std::string line;
    bool property = false;
    while (std::getline(file, line) && line != "end_header")
      if (line == "property double signed_deviation") property = true;
    EXPECT_TRUE(property);
    const gui::ComposedView& view = frame.views[static_cast<std::size_t>(v)];
    for (Eigen::Index i = 0; i < c.mesh.V.rows(); ++i) {
      double x = 0, y = 0, z = 0, value = 0;
      file >> x >> y >> z >> value;
      ASSERT_EQ(Eigen::RowVector3d(x, y, z), view.V.row(i)) << i;
      ASSERT_EQ(value, view.coloring.values(i)) << i;
    }
    for (Eigen::Index t = 0; t < c.mesh.F.rows(); ++t) {
      int n = 0, a = 0, b = 0, d = 0;
      file >> n >> a >> b >> d;
      ASSERT_EQ(n, 3);
      ASSERT_EQ(Eigen::RowVector3i(a, b, d), c.mesh.F.row(t)) << t;
    }
  }
  in.mode = gui::ColorMode::Shading;
  const gui::ComposedFrame plain = gui::FrameComposer().compose(in);
  std::vector<gui::ViewValues> none{{"view 1", &plain.views[0].coloring, &plain.views[0].V}};
  EXPECT_THROW(gui::writeViewValues(dir / "none.csv", in.mode, none, c.mesh.F), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "none.csv"));
}

// "skin": the file's own linear blend skinning. LBS with the file's own weights
// (solver `file`) reproduces it, so the distance is ~0; the rest pose is not it.
TEST(FrameComposer, TheOwnSkinReferenceIsTheFilesLinearBlendSkinning) {
  Fixture* f = fixture();
  if (!f) GTEST_SKIP() << "needs the lbs, dqs and faulty plugins";
  const std::string file = SKINNING_SHARED_DATA_DIR "/gltf/RiggedSimple/RiggedSimple.gltf";
  const Registry& r = f->plugins.registry();
  if (!std::filesystem::exists(file) || !r.weightSolvers.find("file")) GTEST_SKIP() << "needs RiggedSimple and `file`";
  auto bench = Workbench::create(r, std::make_shared<const Character>(loadCharacter(r, file)));
  const Character& c = bench->character();
  ASSERT_TRUE(c.weights.has_value());
  const MethodSet own = bench->resolve({{}, {"file", {}}, {"lbs", {}}});
  std::unique_ptr<Session> lbs = bench->session(own);
  gui::FrameInput in;
  in.character = &c;
  in.registry = &r;
  in.views = {{lbs.get(), own, {}, "skin"}, {lbs.get(), own, {}, "rest"}};
  in.ready = true;
  in.duration = c.animation->defaultDuration();
  in.time = 0.4 * in.duration;
  in.pose = c.animation->sample(in.time, in.duration);
  in.mode = gui::ColorMode::Difference;
  const gui::ComposedFrame frame = gui::FrameComposer().compose(in);
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  ASSERT_EQ(frame.views[0].coloring.values.size(), c.mesh.V.rows());
  EXPECT_LT(frame.views[0].coloring.values.maxCoeff(), 1e-9 * diagonal);
  EXPECT_EQ(frame.views[0].coloring.referenceName, "own skin");
  EXPECT_GT(frame.views[1].coloring.values.maxCoeff(), 1e-3 * diagonal) << "the pose moved the mesh";
  // A character without its own weights refuses "skin" in the readout.
  gui::FrameInput plain = twoViews(*f, gui::ColorMode::Difference);
  plain.views[0].reference = "skin";
  const gui::ComposedFrame refused = gui::FrameComposer().compose(plain);
  EXPECT_EQ(refused.views[0].coloring.values.size(), 0);
  EXPECT_TRUE(refused.views[0].coloring.readout.contains("without its own skin weights"))
      << refused.views[0].coloring.readout.toStdString();
}
