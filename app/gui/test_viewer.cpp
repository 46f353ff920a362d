// Drives the real viewer window on the default character under Xvfb: the
// pipeline sets up, frames render, side-by-side comparison shows two meshes, the
// parameter form follows the plugin's declaration, and bad input is reported.
// With the faulty test plugin (tests/support/faulty_plugin): no fault of a plugin
// crashes the window, each is reported once, and the window stays usable.
// ViewerCommandLine.* (test_viewer_command_line.cpp, in the same executable) run
// the real skinning-viewer binary: option checking before the display is opened,
// headless errors, and checked, atomic writes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QLabel>
#include <QPainter>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QSurfaceFormat>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "colors.h"
#include "experiment.h"
#include "main_window.h"
#include "mesh_view.h"
#include "parameter_form.h"
#include "scratch_folder.h"
#include "skinning/parallel.h"
#include "test_viewer_support.h"

using namespace skinning;
namespace fs = std::filesystem;

// The default plugins, loaded once (test_viewer_posing.cpp uses them too).
PluginManager& plugins() {
  static PluginManager manager;
  static bool loaded = false;
  if (!loaded) {
    manager.loadDefaultPaths();
    loaded = true;
  }
  return manager;
}

namespace {

gui::ViewerSettings defaults() {
  gui::ViewerSettings s;
  s.dataset = SKINNING_SOURCE_DATA_DIR "/default";
  s.views.front().deformer = MethodChoice{"rigid", {}};  // the example plugin: always built with the viewer
  return s;
}

}  // namespace

TEST(Viewer, RendersTheDefaultCharacter) {
  gui::MainWindow window(plugins(), defaults());
  window.resize(1000, 700);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  const QImage frame = window.renderAt(1.0, QSize(600, 400));
  ASSERT_FALSE(frame.isNull());
  EXPECT_EQ(frame.size(), QSize(600, 400));
  const double c = coverage(frame, 0, frame.width());
  EXPECT_GT(c, 0.03) << "the mesh should cover part of the view";
  EXPECT_LT(c, 0.9);
  // The animation moves the mesh: two times give different pictures.
  EXPECT_NE(window.renderAt(0.0), window.renderAt(window.duration() * 0.5));
}

// A glTF file opens like a folder, with its own weights, and its clips can be chosen.
TEST(Viewer, OpensAGltfFileAndChoosesItsClip) {
  const std::string file = SKINNING_SOURCE_DATA_DIR "/../../shared/data/gltf/RiggedSimple/RiggedSimple.gltf";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " not found";
  if (!plugins().registry().characterReaders.find("gltf")) GTEST_SKIP() << "the gltf plugin is not built";
  gui::ViewerSettings s = defaults();
  s.dataset = QString::fromStdString(file);
  s.views.front().solver = MethodChoice{"file", {}};
  s.views.front().deformer = MethodChoice{"lbs", {}};
  gui::MainWindow window(plugins(), s);
  window.resize(900, 600);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  auto* clip = window.findChild<QComboBox*>("clip");
  ASSERT_NE(clip, nullptr);
  // 0, 1, one after another, at once (RiggedSimple's two clips animate different joints: at once by default)
  ASSERT_EQ(clip->count(), 4);
  EXPECT_TRUE(clip->isVisible());
  EXPECT_EQ(clip->currentData().toString(), "together");
  EXPECT_EQ(clip->itemData(2).toString(), "all");
  const QImage start = window.renderAt(0.0), middle = window.renderAt(1.0);
  EXPECT_GT(coverage(middle, 0, middle.width()), 0.01);
  EXPECT_NE(start, middle);
  clip->activated(1);  // clip 1 alone
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  EXPECT_EQ(window.findChild<QComboBox*>("clip")->currentData().toString(), "1");
}

TEST(Viewer, ComparesTwoDeformersSideBySide) {
  gui::ViewerSettings s = defaults();
  s.views.push_back(s.views.front());
  s.colorMode = "weights";
  gui::MainWindow window(plugins(), s);
  window.resize(1200, 600);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  const QImage both = window.renderAt(2.0);
  EXPECT_GT(coverage(both, 0, both.width() / 2), 0.02);
  EXPECT_GT(coverage(both, both.width() / 2, both.width()), 0.02);
}

TEST(Viewer, ReportsAnUnknownPluginInsteadOfCrashing) {
  gui::ViewerSettings s = defaults();
  s.views.front().deformer = MethodChoice{"no-such-deformer", {}};
  gui::MainWindow window(plugins(), s);
  window.show();
  EXPECT_FALSE(window.waitUntilReady());
  EXPECT_FALSE(window.lastError().isEmpty());
}

TEST(ParameterForm, BuildsOneFieldPerDeclaredParameterAndValidates) {
  gui::ParameterForm form;
  form.setSpecs({ParameterSpec::number("factor", 1.5, 1.0, 4.0, "help"),
                 ParameterSpec::integer("count", 3, 0, 8, "help"), ParameterSpec::flag("trim", true, "help"),
                 ParameterSpec::choice("mode", "a", {"a", "b"}, "help")});
  form.setValue("factor", "2.5");
  form.setValue("mode", "b");
  const auto values = form.assignments();
  ASSERT_EQ(values.size(), 4u);
  EXPECT_EQ(values[0], "factor=2.5");
  EXPECT_EQ(values[1], "count=3");
  EXPECT_EQ(values[2], "trim=true");
  EXPECT_EQ(values[3], "mode=b");
  EXPECT_THROW(form.setValue("factor", "9"), Error);  // out of range
  EXPECT_THROW(form.setValue("unknown", "1"), Error);
}

int occurrences(const QString& text, const QString& fragment) { return static_cast<int>(text.count(fragment)); }

template <class T>
T* widget(gui::MainWindow& window, const QString& name) {
  T* w = window.findChild<T*>(name);
  EXPECT_NE(w, nullptr) << "no widget named " << name.toStdString();
  return w;
}

// ---------------------------------------------------------------------------
// The comparison instrument: difference and quality maps, legends, posing,
// picking, time, experiment files.

namespace {

bool hasDeformers(std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (!plugins().registry().deformers.find(n)) return false;
  return true;
}

gui::ViewerSettings twoViews(const char* first, const char* second) {
  gui::ViewerSettings s = defaults();
  s.views.front().deformer = MethodChoice{first, {}};
  s.views.push_back(s.views.front());
  s.views.back().deformer = MethodChoice{second, {}};
  return s;
}

// Pixels whose color is within `tolerance` (sum of channel differences) of `color`.
int pixelsNear(const QImage& image, const QRect& area, const QColor& color, int tolerance = 30) {
  int count = 0;
  for (int y = std::max(0, area.top()); y <= std::min(image.height() - 1, area.bottom()); ++y)
    for (int x = std::max(0, area.left()); x <= std::min(image.width() - 1, area.right()); ++x) {
      const QColor c = image.pixelColor(x, y);
      if (std::abs(c.red() - color.red()) + std::abs(c.green() - color.green()) + std::abs(c.blue() - color.blue()) <=
          tolerance)
        ++count;
    }
  return count;
}

void show(gui::MainWindow& window) {
  window.resize(1300, 800);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
}

}  // namespace

// A view compared with itself is zero everywhere (every vertex the ramp's
// zero color); LBS against DQS at a 150 degree twist is not, and the readout
// gives the numbers.
TEST(ViewerComparison, DifferenceMapIsZeroAgainstItselfAndNotAgainstDqsAtATwist) {
  if (!hasDeformers({"lbs", "dqs"})) GTEST_SKIP() << "needs lbs and dqs";
  gui::ViewerSettings s = twoViews("lbs", "lbs");
  s.colorMode = "difference";
  s.poseSource = "rest";
  s.bone = 1;
  s.boneRotations.assign(4, BoneRotation{});
  s.boneRotations[1].twist = 150;
  {
    gui::MainWindow window(plugins(), s);
    show(window);
    window.renderAt(0.0);
    const gui::ViewColoring& same = window.coloring(1);
    EXPECT_EQ(same.max, 0.0);
    const Eigen::RowVector3d zero = gui::errorColor(0.0);
    for (Eigen::Index i = 0; i < same.colors.rows(); ++i) ASSERT_LT((same.colors.row(i) - zero).norm(), 1e-12) << i;
    EXPECT_TRUE(same.readout.contains("RMS 0 (0%)")) << same.readout.toStdString();
  }
  s.views.back().deformer = MethodChoice{"dqs", {}};
  gui::MainWindow window(plugins(), s);
  show(window);
  window.renderAt(0.0);
  const gui::ViewColoring& twisted = window.coloring(1);
  const double diagonal = boundingBoxDiagonal(Character::load(SKINNING_SOURCE_DATA_DIR "/default").mesh.V);
  EXPECT_GT(twisted.max, 0.01 * diagonal) << "DQS keeps the volume LBS loses at a 150 degree twist";
  EXPECT_GT(twisted.rms, 0.0);
  EXPECT_TRUE(twisted.readout.contains("of diagonal")) << twisted.readout.toStdString();
  EXPECT_EQ(window.view(1)->legend().hi, twisted.max) << "automatic range: 0 to the largest distance";
  // The same numbers with a fixed range: the legend keeps it, the colors saturate.
  s.fixedRange = true;
  s.rangeLo = 0;
  s.rangeHi = 0.5 * twisted.max;
  gui::MainWindow fixed(plugins(), s);
  show(fixed);
  fixed.renderAt(0.0);
  EXPECT_NEAR(fixed.view(1)->legend().hi, 0.5 * twisted.max, 1e-6) << "the range boxes keep 6 decimals";
  EXPECT_NEAR(fixed.coloring(1).max, twisted.max, 1e-12);
}

// Every color mode but shading has a legend, and it is drawn into the picture.
TEST(ViewerComparison, EveryColorModeHasALegendInTheScreenshot) {
  gui::ViewerSettings s = defaults();
  s.poseSource = "example";
  for (const QString& mode : gui::colorModeNames()) {
    SCOPED_TRACE(mode.toStdString());
    s.colorMode = mode;
    gui::MainWindow window(plugins(), s);
    show(window);
    const QImage with = window.renderAt(0.0, QSize(640, 400));
    EXPECT_EQ(with.size(), QSize(640, 400));
    const gui::Legend legend = window.view(0)->legend();
    if (mode == "shading") {
      EXPECT_TRUE(legend.empty());
      continue;
    }
    ASSERT_FALSE(legend.empty());
    EXPECT_FALSE(legend.title.isEmpty());
    window.view(0)->setLegend({});
    const QImage without = window.view(0)->render(QSize(640, 400));
    int changed = 0;
    for (int y = 0; y < 400; ++y)
      for (int x = 0; x < 640; ++x) changed += with.pixel(x, y) != without.pixel(x, y);
    EXPECT_GT(changed, 300) << "the legend is part of the image";
    if (!legend.colors.empty()) {
      // The bar's two ends are on the right-hand side of the picture.
      const QRect right(400, 0, 240, 400);
      EXPECT_GT(pixelsNear(with, right, legend.colors.front()), 10);
      EXPECT_GT(pixelsNear(with, right, legend.colors.back()), 10);
    }
  }
}

// The legend has a margin of its own: the scene is framed left of the color bar
// (and above the bone swatches), so no mesh pixel lies under the legend, and the
// fitted camera fills most of what is left.
TEST(ViewerComparison, TheLegendHasItsOwnMarginAndTheMeshFillsTheRest) {
  gui::ViewerSettings s = defaults();
  s.poseSource = "rest";
  const QSize size(900, 420);
  for (const char* mode : {"weights", "handles"}) {
    SCOPED_TRACE(mode);
    s.colorMode = mode;
    gui::MainWindow window(plugins(), s);
    show(window);
    window.renderAt(0.0, size);
    window.frameShownMeshes();  // as --screenshot does
    window.renderAt(0.0, size);
    gui::MeshView* view = window.view(0);
    const QRect scene = view->sceneRect(size);
    const bool bar = std::string(mode) == "weights";
    if (bar)
      EXPECT_LT(scene.right(), size.width() - 80) << "a column for the bar and its labels";
    else
      EXPECT_LT(scene.bottom(), size.height() - 30) << "rows for the swatches";
    const QImage with = view->render(size);
    // The same view without the mesh, the skeleton and the bone numbers: only the scene's pixels change.
    view->setMesh(Eigen::MatrixXd(0, 3), Eigen::MatrixXi(0, 3), Eigen::MatrixXd(0, 3));
    view->setSkeleton(Eigen::MatrixXd(0, 3), Eigen::MatrixXi(0, 3));
    view->setLabels({});
    const QImage without = view->render(size);
    int outside = 0, x0 = size.width(), x1 = -1, y0 = size.height(), y1 = -1;
    for (int y = 0; y < size.height(); ++y)
      for (int x = 0; x < size.width(); ++x) {
        if (with.pixel(x, y) == without.pixel(x, y)) continue;
        if (!scene.contains(x, y)) ++outside;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
    EXPECT_EQ(outside, 0) << "mesh pixels under the legend";
    ASSERT_GE(x1, x0) << "the mesh is drawn";
    // The rest mesh's projected box fills ~88% of the scene's width or height.
    const double fill = std::max(double(x1 - x0 + 1) / scene.width(), double(y1 - y0 + 1) / scene.height());
    EXPECT_GT(fill, 0.7) << x0 << ".." << x1 << " x " << y0 << ".." << y1;
    EXPECT_LE(fill, 1.0);
  }
}

// The character's example poses are the ground truth: at example j, the
// reference-reproducing methods match it, and the map measures it.
TEST(ViewerComparison, GroundTruthAtAnExamplePose) {
  gui::ViewerSettings s = defaults();
  s.colorMode = "difference";
  s.reference = "truth";
  s.poseSource = "example";
  s.example = 2;
  gui::MainWindow window(plugins(), s);
  show(window);
  window.renderAt(0.0);
  EXPECT_TRUE(window.coloring(0).readout.contains("vs example eg2")) << window.coloring(0).readout.toStdString();
  EXPECT_GT(window.coloring(0).max, 0.0) << "rigid skinning does not reproduce the example";
}

TEST(ViewerComparison, QualityMapsReportAreaEdgesVolumeAndInfluences) {
  gui::ViewerSettings s = defaults();
  s.views.front().deformer = MethodChoice{hasDeformers({"lbs"}) ? "lbs" : "rigid", {}};
  s.poseSource = "example";
  for (const char* mode : {"area", "edges", "influences"}) {
    SCOPED_TRACE(mode);
    s.colorMode = mode;
    gui::MainWindow window(plugins(), s);
    show(window);
    window.renderAt(0.0);
    const gui::ViewColoring& c = window.coloring(0);
    EXPECT_FALSE(c.readout.isEmpty());
    if (std::string(mode) != "influences") {
      EXPECT_TRUE(c.readout.contains("volume ")) << c.readout.toStdString();
    }
    if (std::string(mode) == "area") {
      EXPECT_LT(window.view(0)->legend().lo, 0.0) << "signed, symmetric range";
    }
    if (std::string(mode) == "influences") {
      EXPECT_GE(window.view(0)->legend().hi, 2.0);
    }
  }
}

// Up to four views, each with its own methods, laid out 2 x 2; overlay draws
// view 2 in view 1.
TEST(ViewerComparison, FourViewsWithTheirOwnMethodsAndAnOverlay) {
  gui::ViewerSettings s = defaults();
  s.views.resize(4, s.views.front());
  s.views[1].handles = MethodChoice{"cylinder", {}};
  s.views[2].handles = MethodChoice{"geometric", {}};
  s.views[3].deformer = MethodChoice{hasDeformers({"dqs"}) ? "dqs" : "rigid", {}};
  s.colorMode = "handles";
  gui::MainWindow window(plugins(), s);
  show(window);
  EXPECT_EQ(window.viewCount(), 4);
  const QImage grid = window.renderAt(1.0, QSize(800, 600));
  EXPECT_EQ(grid.size(), QSize(800, 600));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(window.view(i)->caption().contains(QString("view %1").arg(i + 1)));
  EXPECT_TRUE(window.view(1)->caption().contains("cylinder handles"));
  EXPECT_NE(window.coloring(0).colors, window.coloring(1).colors) << "file vs cylinder handles";
  widget<QCheckBox>(window, "overlay")->setChecked(true);
  const QImage overlaid = window.renderAt(1.0, QSize(400, 300));
  EXPECT_EQ(overlaid.size(), QSize(400, 300));
  EXPECT_TRUE(window.view(0)->caption().contains("translucent"));
  EXPECT_FALSE(window.view(1)->isVisible());
}

// Changing only the deformer keeps the handles and weights (no new solve).
TEST(ViewerComparison, ADeformerChangeDoesNotSolveTheWeightsAgain) {
  if (!hasDeformers({"dqs"})) GTEST_SKIP();
  gui::MainWindow window(plugins(), defaults());
  show(window);
  auto* log = widget<QPlainTextEdit>(window, "log");
  const int solved = occurrences(log->toPlainText(), "weights harmonic:");
  widget<QComboBox>(window, "deformerCombo")->setCurrentText("dqs");
  ASSERT_TRUE(window.waitUntilReady());
  EXPECT_EQ(occurrences(log->toPlainText(), "weights harmonic:"), solved);
  EXPECT_EQ(occurrences(log->toPlainText(), "weights harmonic reused"), 1);
}

// The threads box sets the process-wide thread count; the picture does not change.
TEST(ViewerComparison, TheThreadsBoxChangesTheThreadCountAndNothingElse) {
  gui::MainWindow window(plugins(), defaults());
  show(window);
  auto* threads = widget<QSpinBox>(window, "threads");
  EXPECT_EQ(threads->value(), 0);  // all cores unless --threads said otherwise
  const QImage all = window.renderAt(1.0);
  threads->setValue(1);
  EXPECT_EQ(threadCount(), 1);
  EXPECT_NE(widget<QPlainTextEdit>(window, "log")->toPlainText().indexOf("threads: 1"), -1);
  const QImage one = window.renderAt(1.0);
  EXPECT_TRUE(one == all);
  threads->setValue(0);
  EXPECT_EQ(threadCount(), hardwareThreads());
}

// Posing the selected bone by its sliders changes the mesh; reset restores it.
// A click on a bone selects it; Ctrl+click on the mesh inspects a vertex.
TEST(ViewerComparison, PosePickAndInspect) {
  gui::ViewerSettings s = defaults();
  s.poseSource = "rest";
  gui::MainWindow window(plugins(), s);
  show(window);
  window.selectBone(2);
  EXPECT_EQ(widget<QSpinBox>(window, "bone")->value(), 2);
  const QImage rest = window.renderAt(0.0, QSize(500, 400));
  widget<QSlider>(window, "bend")->setValue(60);
  const QImage bent = window.renderAt(0.0, QSize(500, 400));
  EXPECT_NE(rest, bent);
  window.setBoneRotation(2, {});
  EXPECT_EQ(window.renderAt(0.0, QSize(500, 400)), rest);

  const Character c = Character::load(SKINNING_SOURCE_DATA_DIR "/default");
  gui::MeshView* view = window.view(0);
  for (int bone : {0, 3}) {
    const Eigen::Vector3d middle = 0.5 * (c.skeleton.heads().row(bone) + c.skeleton.tails().row(bone)).transpose();
    const QVector3D p = view->project(middle);
    EXPECT_EQ(window.pickBone(0, QPoint(int(p.x()), int(p.y()))), bone);
    EXPECT_EQ(window.selectedBone(), bone);
  }
  EXPECT_EQ(window.pickBone(0, QPoint(2, 2)), -1) << "nothing near the corner";
  // The vertex nearest the camera among those under the cursor.
  const QVector3D p = view->project(c.mesh.V.row(100).transpose());
  const int picked = window.pickVertex(0, QPoint(int(p.x()), int(p.y())));
  ASSERT_GE(picked, 0);
  EXPECT_LE(std::hypot(view->project(c.mesh.V.row(picked).transpose()).x() - p.x(),
                       view->project(c.mesh.V.row(picked).transpose()).y() - p.y()),
            8.5);
  EXPECT_TRUE(window.inspectorText().contains(QString("vertex %1").arg(picked)));
  EXPECT_TRUE(window.inspectorText().contains("weights")) << window.inspectorText().toStdString();
}

// The stress animation twists the selected bone to 180 degrees at mid-time and
// bends it to 150 at the end.
TEST(ViewerComparison, StressAnimationTwistsThenBends) {
  gui::ViewerSettings s = defaults();
  s.poseSource = "stress";
  s.bone = 1;
  gui::MainWindow window(plugins(), s);
  show(window);
  const double D = window.duration();
  const QImage start = window.renderAt(0.0, QSize(400, 300));
  {
    gui::ViewerSettings rest = s;
    rest.poseSource = "rest";
    gui::MainWindow atRest(plugins(), rest);
    show(atRest);
    const QImage restImage = atRest.renderAt(0.0, QSize(400, 300));
    EXPECT_EQ(restImage, start) << "the stress test starts at the rest pose";
  }
  EXPECT_NE(window.renderAt(0.5 * D, QSize(400, 300)), start);
  EXPECT_NE(window.renderAt(D, QSize(400, 300)), window.renderAt(0.5 * D, QSize(400, 300)));
}

// Playback follows the wall clock (time = elapsed x speed), and the slider
// and the time label follow the time, also after the duration changes.
TEST(ViewerComparison, PlaybackOnARealClockAndTheSliderInSync) {
  gui::MainWindow window(plugins(), defaults());
  show(window);
  const double D = window.duration();
  window.renderAt(0.0);
  window.advance(0.25);
  window.advance(0.25);
  EXPECT_NEAR(window.time(), 0.5, 1e-12);
  auto* slider = widget<QSlider>(window, "timeSlider");
  auto* label = widget<QLabel>(window, "timeLabel");
  EXPECT_EQ(slider->value(), std::lround(1000 * 0.5 / D));
  EXPECT_TRUE(label->text().startsWith("t = 0.500")) << label->text().toStdString();
  widget<QDoubleSpinBox>(window, "duration")->setValue(2 * D);
  EXPECT_NEAR(window.time(), 0.5, 1e-12);
  EXPECT_EQ(slider->value(), std::lround(1000 * 0.5 / (2 * D)));
  window.advance(4 * D);  // loops
  EXPECT_GE(window.time(), 0.0);
  EXPECT_LE(window.time(), 2 * D);
  // Real clock: playing for ~0.3 s of wall time advances ~0.3 s of animation.
  widget<QPushButton>(window, "play")->setChecked(true);
  const double before = window.time();
  QElapsedTimer wall;
  wall.start();
  while (wall.elapsed() < 300) QApplication::processEvents(QEventLoop::AllEvents, 10);
  widget<QPushButton>(window, "play")->setChecked(false);
  double advanced = window.time() - before;
  if (advanced < 0) advanced += 2 * D;
  EXPECT_NEAR(advanced, wall.elapsed() / 1000.0, 0.12);
}

// An experiment file reproduces the state and the picture.
TEST(ViewerComparison, ExperimentFilesRoundTripTheWholeState) {
  gui::ViewerSettings s = twoViews("rigid", hasDeformers({"dqs"}) ? "dqs" : "rigid");
  s.colorMode = "difference";
  s.bone = 2;
  s.boneRotations.assign(4, BoneRotation{});
  s.boneRotations[2] = BoneRotation{45, 20, 0};
  s.time = 0.7;
  s.render.wireframe = true;
  gui::MainWindow window(plugins(), s);
  show(window);
  window.findChild<gui::MeshView*>("viewA")->update();
  const QImage original = window.renderAt(0.7, QSize(600, 300));
  const skinning::test::ScratchFolder dir("viewer");
  const fs::path file = dir / "experiment.json";
  window.saveExperiment(QString::fromStdString(file.string()));
  const gui::ViewerSettings loaded = gui::readExperiment(QString::fromStdString(file.string()));
  EXPECT_EQ(loaded.views.size(), 2u);
  EXPECT_EQ(loaded.views[1].deformer.name, s.views[1].deformer.name);
  EXPECT_EQ(loaded.colorMode, "difference");
  EXPECT_EQ(loaded.bone, 2);
  ASSERT_GE(loaded.boneRotations.size(), 3u);
  EXPECT_EQ(loaded.boneRotations[2].twist, 45);
  EXPECT_EQ(loaded.boneRotations[2].bend, 20);
  EXPECT_TRUE(loaded.render.wireframe);
  ASSERT_TRUE(loaded.camera.has_value());
  gui::MainWindow again(plugins(), loaded);
  show(again);
  const QImage reproduced = again.renderAt(0.7, QSize(600, 300));
  EXPECT_EQ(reproduced, original);
  // Bad files name the file and the key.
  std::ofstream(file) << R"({"version": 1, "color": {"mode": 3}})";
  try {
    gui::readExperiment(QString::fromStdString(file.string()));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("color.mode"), std::string::npos) << e.what();
  }
  std::ofstream(file) << "{not json";
  EXPECT_THROW(gui::readExperiment(QString::fromStdString(file.string())), Error);
  // Unknown and misspelt keys are refused by name (they used to leave their setting at its default).
  for (const auto& [json, key] : std::vector<std::pair<std::string, std::string>>{
           {R"({"version": 1, "bogus_key": 1})", ":1: \"bogus_key\": unknown key"},
           {R"({"version": 1, "views": [{"deformerr": {"name": "dqs"}}]})", "\"views[0].deformerr\": unknown key"},
           {R"({"version": 1, "views": [{"deformer": {"nmae": "dqs"}}]})", "\"views[0].deformer.nmae\""},
           {R"({"version": 1, "pose": {"bones": [{"bone": 1, "twits": 30}]}})", "\"pose.bones[0].twits\""}}) {
    std::ofstream(file, std::ios::trunc) << json;
    try {
      gui::readExperiment(QString::fromStdString(file.string()));
      ADD_FAILURE() << json << " was read";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  // A posed bone the character does not have is an error in the window, not dropped.
  gui::ViewerSettings extra = defaults();
  extra.boneRotations.assign(100, BoneRotation{});
  extra.boneRotations[99] = BoneRotation{30, 0, 0};
  gui::MainWindow posed(plugins(), extra);
  posed.show();
  EXPECT_FALSE(posed.waitUntilReady());
  EXPECT_NE(posed.lastError().toStdString().find("posed bone 99 does not exist"), std::string::npos)
      << posed.lastError().toStdString();
}

// ---------------------------------------------------------------------------
// Plugin faults, in the window.

// Saves the whole window (controls, views, log) when SKINNING_VIEWER_TEST_SNAPSHOTS
// names a folder, to look at the error states.
void snapshot(gui::MainWindow& window, const QString& name) {
  const char* dir = std::getenv("SKINNING_VIEWER_TEST_SNAPSHOTS");
  if (!dir) return;
  // QWidget::grab() leaves out what the views paint over OpenGL (the captions):
  // draw their framebuffers over it.
  QImage image = window.grab().toImage();
  QPainter painter(&image);
  for (auto* view : window.findChildren<gui::MeshView*>())
    if (view->isVisible()) painter.drawImage(view->mapTo(&window, QPoint(0, 0)), view->grabFramebuffer());
  painter.end();
  image.save(QString::fromLocal8Bit(dir) + "/" + name + ".png");
}

// Switches `kind` (handles | solver | deformer) to the faulty plugin with each
// fault that throws: the window reports it, still draws (the rest mesh with the
// error), and the good method sets up again.
void expectEveryThrownFaultIsReportedAndRecovered(const QString& kind, const QString& good,
                                                  const std::vector<std::string>& extra = {}) {
  gui::MainWindow window(plugins(), defaults());
  window.resize(1000, 700);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  auto* combo = widget<QComboBox>(window, kind + "Combo");
  auto* form = widget<gui::ParameterForm>(window, kind + "Form");
  auto* status = widget<QLabel>(window, "status");
  auto* log = widget<QPlainTextEdit>(window, "log");
  ASSERT_TRUE(combo && form && status && log);
  ASSERT_GE(combo->findText("faulty"), 0) << "the faulty plugin is not loaded (SKINNING_PLUGIN_PATH)";
  for (const char* fault : {"error", "custom", "int", "bad_alloc"}) {
    SCOPED_TRACE(std::string(kind.toStdString()) + " fault=" + fault);
    combo->setCurrentText("faulty");
    form->setValue("fault", fault);
    for (const auto& assignment : extra)
      form->setValue(assignment.substr(0, assignment.find('=')), assignment.substr(assignment.find('=') + 1));
    EXPECT_FALSE(window.waitUntilReady());
    EXPECT_TRUE(window.lastError().contains("faulty")) << window.lastError().toStdString();
    EXPECT_TRUE(status->text().contains("faulty")) << status->text().toStdString();
    EXPECT_TRUE(log->toPlainText().contains("error: " + window.lastError()));
    const QImage image = window.renderAt(0.5);
    EXPECT_GT(coverage(image, 0, image.width()), 0.02) << "the rest mesh is shown";
    EXPECT_TRUE(widget<gui::MeshView>(window, "viewA")->caption().contains("faulty"));
    if (std::string(fault) == "int") snapshot(window, "setup_error_" + kind);

    combo->setCurrentText(good);
    ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
    EXPECT_TRUE(window.lastError().isEmpty());
    EXPECT_EQ(status->text(), "ready");
    EXPECT_NE(window.renderAt(0.0), window.renderAt(window.duration() * 0.5)) << "animates again";
  }
}

TEST(ViewerFaults, HandleSelectorFaultsAreReportedAndTheWindowStaysUsable) {
  expectEveryThrownFaultIsReportedAndRecovered("handles", "file");
}

TEST(ViewerFaults, WeightSolverFaultsAreReportedAndTheWindowStaysUsable) {
  expectEveryThrownFaultIsReportedAndRecovered("solver", "harmonic");
}

TEST(ViewerFaults, DeformerBindFaultsAreReportedAndTheWindowStaysUsable) {
  expectEveryThrownFaultIsReportedAndRecovered("deformer", "rigid", {"stage=bind"});
}

// A deformer that binds but fails on every frame: reported once, its view shows
// the rest pose with the error, the other view keeps playing, and choosing
// another deformer brings the view back.
TEST(ViewerFaults, DeformerFailingOnFramesIsReportedOnceAndTheOtherViewKeepsPlaying) {
  for (const std::string fault : {"nan", "wrong-size", "error", "int"}) {
    SCOPED_TRACE("fault=" + fault);
    gui::ViewerSettings s = defaults();
    s.views.front().deformer = MethodChoice{"faulty", {"fault=" + fault, "stage=deform"}};
    s.views.push_back(s.views.front());
    s.views.back().deformer = MethodChoice{"rigid", {}};
    gui::MainWindow window(plugins(), s);
    window.resize(1200, 600);
    window.show();
    // Binding works; the first frame, drawn as soon as the set-up is done, fails.
    EXPECT_FALSE(window.waitUntilReady());
    auto* viewA = widget<gui::MeshView>(window, "viewA");
    auto* viewB = widget<gui::MeshView>(window, "viewB");
    auto* log = widget<QPlainTextEdit>(window, "log");
    auto* status = widget<QLabel>(window, "status");
    ASSERT_TRUE(viewA && viewB && log && status);
    std::vector<QImage> left, right;
    for (int i = 0; i < 6; ++i) {
      window.renderAt(window.duration() * i / 5.0);
      left.push_back(viewA->grabFramebuffer());
      right.push_back(viewB->grabFramebuffer());
    }
    EXPECT_TRUE(window.lastError().contains("faulty")) << window.lastError().toStdString();
    EXPECT_EQ(occurrences(log->toPlainText(), "error: "), 1) << log->toPlainText().toStdString();
    EXPECT_EQ(occurrences(log->toPlainText(), window.lastError()), 1);
    EXPECT_TRUE(status->text().contains(window.lastError()));
    EXPECT_TRUE(viewA->caption().contains("deformation failed"))
        << "a frame error, not a set-up error: " << viewA->caption().toStdString();
    EXPECT_TRUE(viewA->caption().contains(window.lastError()));
    EXPECT_GT(coverage(left[3], 0, left[3].width()), 0.02) << "the failing view shows the rest mesh";
    EXPECT_EQ(left[1], left[4]) << "the failing view is not deformed any more";
    EXPECT_NE(right[0], right[3]) << "the other view keeps playing";
    if (fault == "nan") snapshot(window, "deform_error_nan");

    widget<QComboBox>(window, "deformerCombo")->setCurrentText("rigid");
    ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
    window.renderAt(0.0);
    const QImage a0 = viewA->grabFramebuffer();
    window.renderAt(window.duration() * 0.5);
    EXPECT_NE(a0, viewA->grabFramebuffer()) << "rebuilt: the view deforms again";
    EXPECT_TRUE(window.lastError().isEmpty()) << window.lastError().toStdString();
    EXPECT_FALSE(viewA->caption().contains("failed"));
  }
}

int main(int argc, char** argv) {
  // The faulty test plugin, for this process and the viewers it runs.
  std::string path = SKINNING_FAULTY_PLUGIN_DIR;
  if (const char* previous = std::getenv("SKINNING_PLUGIN_PATH"); previous && *previous)
    path += std::string(":") + previous;
  setenv("SKINNING_PLUGIN_PATH", path.c_str(), 1);
  QSurfaceFormat format;
  format.setVersion(3, 3);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  QSurfaceFormat::setDefaultFormat(format);
  QApplication app(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
