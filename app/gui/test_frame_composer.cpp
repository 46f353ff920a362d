// The viewer's per-frame work without widgets (frame_composer.h), on the default
// character: positions are Session::deform's at the pose, exactly; colors,
// legends and the skeleton drawing have their shapes; captions name the methods
// and follow the color mode; a deformer failing on a frame is reported once and
// not called again; the skeleton style and bone numbers of comparisons and bone
// modes; file parameters captioned by file name; the bone palette's contrast;
// the self-intersection flag of the volume readout. No display is needed:
// nothing here creates a widget.
#include <gtest/gtest.h>

#include <QRegularExpression>
#include <cmath>
#include <filesystem>
#include <memory>
#include <ostream>

#include "colors.h"
#include "frame_composer.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/workbench.h"
#include "test_composer_fixture.h"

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
  in.views = {{f.lbs.get(), f.lbsSetup, {}}, {f.dqs.get(), f.dqsSetup, {}}};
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
  in.views = {{nullptr, f->lbsSetup, {}}};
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
  in.views.front() = {faulty.get(), setup, {}};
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
  in.views = {{lbs.get(), lbsSetup, {}}, {dqs.get(), dqsSetup, {}}};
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
