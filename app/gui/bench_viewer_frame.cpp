// The viewer's per-frame CPU work on context-aware (18k vertices, 28 bones),
// reference handles, harmonic weights, through the real plugin modules
// (PluginManager, as the viewer loads them), single thread. Run with
// --benchmark_repetitions=5 --benchmark_report_aggregates_only=true.
//
//   BM_ViewerDeform/<deformer>      sample the animation, forward kinematics, Session::deform
//   BM_ViewerColors/<mode>          colorViews for one view (legend and readout included);
//                                   difference, signed and the weight differences compare
//                                   with a second, DQS view (two views colored: an upper bound)
//   BM_ViewerFill                   vertex normals and the interleaved vertex buffer of one view
//   BM_ViewerTextureCoordinates     the texture and checker modes' UV buffer (once per character, not per
//                                   frame), with synthetic UVs (context-aware has none): x and y of the rest
//                                   mesh scaled to [0, 1]
//   BM_ViewerFrame/<deformer>/<mode> all three: the CPU time of one frame of one view
//   BM_ViewerCompose/<deformer>/<mode> what the window runs per frame without the upload:
//                                   FrameComposer::compose for one view (pose, deform, colors,
//                                   skeleton mesh, caption), then the vertex buffer
//   BM_ViewerComposeSlice/<deformer>/<mode> BM_ViewerCompose with the slice plane on (across bone 3 at
//                                   its joint): minus BM_ViewerCompose, the slice's CPU time per view
//   BM_ViewerCrossSection           core's crossSection alone, one deformed view
//   BM_MetricsPlotPaint             the metrics panel's repaint when the time marker moves:
//                                   4 plots of 2 views x 60 samples, 1200 x 420 pixels
//                                   (QT_QPA_PLATFORM=offscreen unless set)
//   BM_MetricsSample/<deformer>     one sample of the panel's background computation for one
//                                   view: deform, PoseMeter (no self-intersections), twist collapse
//   BM_ViewerGizmo                  the rotation gizmo of one view per frame: FK, the rings
//                                   (rotation_gizmo.h), the hover test and the painting
//                                   (QPainter on an 800 x 600 image)
//   BM_ViewerKeyedClip              the pose source "clip": a clip of 10 keys posing every
//                                   bone, sampled (SLERP) with hand rotations on top
//
// Draw time (GPU upload and draw calls) is measured by the window itself
// (FrameTiming::draw, shown in the timing line) since it needs a GL context.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

#include <QApplication>
#include <QImage>
#include <QMatrix4x4>
#include <QPainter>
#include <cmath>

#include "color_modes.h"
#include "frame_composer.h"
#include "metrics_panel.h"
#include "rotation_gizmo.h"
#include "skinning/error.h"
#include "skinning/keyed_clip.h"
#include "skinning/metrics.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/workbench.h"
#include "vertex_buffer.h"

namespace {

using namespace skinning;

struct Fixture {
  PluginManager plugins;
  std::unique_ptr<Session> lbs, dqs;
  double duration = 1;
  bool closed = false;
  std::unique_ptr<EdgeDistortionMeter> edgeMeter;
};

Fixture* fixture() {
  static std::unique_ptr<Fixture> f;
  static bool tried = false;
  if (tried) return f.get();
  tried = true;
  const char* env = std::getenv("SKINNING_SHARED_DATA");
  const std::filesystem::path dir =
      std::filesystem::path(env && *env ? env : SKINNING_SHARED_DATA_DIR) / "context-aware";
  if (!std::filesystem::exists(dir / "rest.obj")) return nullptr;
  setWarningSink([](const std::string&) {});
  auto p = std::make_unique<Fixture>();
  p->plugins.loadDefaultPaths();
  const Registry& r = p->plugins.registry();
  if (!r.deformers.find("lbs") || !r.deformers.find("dqs") || !r.weightSolvers.find("harmonic")) return nullptr;
  // As the viewer sets its views up: one workbench, the weights solved once.
  auto bench = Workbench::create(r, std::make_shared<const Character>(Character::load(dir)));
  p->lbs = bench->session({{"file", {}}, {"harmonic", {}}, {"lbs", {}}});
  p->dqs = bench->session({{"file", {}}, {"harmonic", {}}, {"dqs", {}}});
  p->duration = p->lbs->character().animation->defaultDuration();
  p->closed = isClosedSurface(p->lbs->character().mesh.F);
  p->edgeMeter = std::make_unique<EdgeDistortionMeter>(p->lbs->character().mesh.V, p->lbs->character().mesh.F);
  f = std::move(p);
  return f.get();
}

Session& session(Fixture& f, const std::string& deformer) { return deformer == "dqs" ? *f.dqs : *f.lbs; }

// One frame of the animation at the i-th of 30 instants.
void deformAt(Fixture& f, Session& s, int i, Eigen::MatrixXd& V) {
  const Character& c = s.character();
  s.deform(forwardKinematics(c.skeleton, c.animation->sample(f.duration * (i % 30) / 29.0, f.duration)), V);
}

std::vector<gui::ViewColoring> colors(Fixture& f, Session& s, gui::ColorMode mode, const Eigen::MatrixXd& V,
                                      const Eigen::MatrixXd& other) {
  gui::ColoringInput input;
  input.mode = mode;
  input.rest = &s.character().mesh;
  input.bone = 3;
  input.closed = f.closed;  // once per mesh, as the window does
  input.edgeMeter = f.edgeMeter.get();
  auto view = [](const Eigen::MatrixXd& positions, const Session& session) {
    gui::ViewFrame frame;
    frame.V = &positions;
    frame.handles = &session.handles();
    frame.weights = &session.weights();
    return frame;
  };
  input.views.push_back(view(V, s));
  // The comparing modes: a second, DQS view, compared with view 1 (the default reference).
  if (gui::comparesWithReference(mode)) input.views.push_back(view(other, *f.dqs));
  return gui::colorViews(input);
}

void BM_ViewerDeform(benchmark::State& state, const std::string& deformer) {
  Fixture* f = fixture();
  if (!f) return state.SkipWithError("context-aware or the plugins are missing");
  Eigen::MatrixXd V;
  int i = 0;
  for (auto _ : state) deformAt(*f, session(*f, deformer), i++, V);
}

void BM_ViewerColors(benchmark::State& state, gui::ColorMode mode) {
  Fixture* f = fixture();
  if (!f) return state.SkipWithError("context-aware or the plugins are missing");
  Eigen::MatrixXd V, other;
  deformAt(*f, *f->lbs, 15, V);
  deformAt(*f, *f->dqs, 15, other);
  for (auto _ : state) benchmark::DoNotOptimize(colors(*f, *f->lbs, mode, V, other));
}

void BM_ViewerFill(benchmark::State& state) {
  Fixture* f = fixture();
  if (!f) return state.SkipWithError("context-aware or the plugins are missing");
  Eigen::MatrixXd V;
  deformAt(*f, *f->lbs, 15, V);
  const Eigen::MatrixXd C = Eigen::MatrixXd::Constant(V.rows(), 3, 0.5);
  gui::VertexBuffer buffer;
  for (auto _ : state) gui::fillVertexBuffer(V, f->lbs->character().mesh.F, &C, {0.8f, 0.8f, 0.8f}, buffer);
}

void BM_ViewerTextureCoordinates(benchmark::State& state) {
  Fixture* f = fixture();
  if (!f) return state.SkipWithError("context-aware or the plugins are missing");
  const Eigen::MatrixXd& V = f->lbs->character().mesh.V;
  const Eigen::RowVector2d lo = V.leftCols(2).colwise().minCoeff(), hi = V.leftCols(2).colwise().maxCoeff();
  const Eigen::MatrixXd UV = (V.leftCols(2).rowwise() - lo).array().rowwise() / (hi - lo).array();
  std::vector<float> buffer;
  for (auto _ : state) {
    gui::fillTextureCoordinates(UV, buffer);
    benchmark::DoNotOptimize(buffer.data());
  }
}

void BM_ViewerFrame(benchmark::State& state, const std::string& deformer, gui::ColorMode mode) {
  Fixture* f = fixture();
  if (!f) return state.SkipWithError("context-aware or the plugins are missing");
  Session& s = session(*f, deformer);
  Eigen::MatrixXd V, other;
  deformAt(*f, *f->dqs, 15, other);
  gui::VertexBuffer buffer;
  int i = 0;
  for (auto _ : state) {
    deformAt(*f, s, i++, V);
    const std::vector<gui::ViewColoring> c = colors(*f, s, mode, V, other);
    gui::fillVertexBuffer(V, s.character().mesh.F, &c.front().colors, {0.8f, 0.8f, 0.8f}, buffer);
  }
}

// core's crossSection of one deformed view by the plane across bone 3 at its joint.
void BM_ViewerCrossSection(benchmark::State& state) {
  Fixture* f = fixture();
  if (!f) return state.SkipWithError("context-aware or the plugins are missing");
  Eigen::MatrixXd V;
  deformAt(*f, *f->lbs, 15, V);
  const Character& c = f->lbs->character();
  const PlaneFrame plane = gui::restSlicePlane(c.skeleton, 3, {});
  for (auto _ : state) benchmark::DoNotOptimize(crossSection(V, c.mesh.F, plane));
}

void BM_ViewerCompose(benchmark::State& state, const std::string& deformer, gui::ColorMode mode, bool slice) {
  Fixture* f = fixture();
  if (!f) return state.SkipWithError("context-aware or the plugins are missing");
  Session& s = session(*f, deformer);
  const Character& c = s.character();
  gui::FrameComposer composer;
  gui::FrameInput input;
  input.character = &c;
  input.registry = &s.registry();
  input.views.push_back({&s, {s.handlesResult().method, s.weightsResult().method, s.deformerMethod()}, {}, {}});
  input.ready = true;
  input.mode = mode;
  input.bone = 3;
  input.slice.on = slice;
  gui::VertexBuffer buffer;
  int i = 0;
  for (auto _ : state) {
    input.time = f->duration * (i++ % 30) / 29.0;
    input.duration = f->duration;
    input.pose = c.animation->sample(input.time, f->duration);
    const gui::ComposedFrame frame = composer.compose(input);
    const gui::ComposedView& view = frame.views.front();
    gui::fillVertexBuffer(view.V, c.mesh.F, &view.coloring.colors, {0.8f, 0.8f, 0.8f}, buffer);
  }
}

void BM_MetricsPlotPaint(benchmark::State& state) {
  if (!QApplication::instance()) {
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
    static int argc = 1;
    static char name[] = "bench_viewer_frame";
    static char* argv[] = {name, nullptr};
    new QApplication(argc, argv);  // lives until the process ends
  }
  auto timeline = std::make_shared<gui::MetricsTimeline>();
  timeline->duration = 4;
  timeline->times = gui::sampleTimes(60, 4);
  timeline->metrics = {gui::TimelineMetric::Volume, gui::TimelineMetric::TwistCollapse, gui::TimelineMetric::AreaChange,
                       gui::TimelineMetric::EdgeDistortion};
  timeline->closedSurface = true;
  timeline->views.resize(2);
  timeline->errors.resize(2);
  timeline->values.assign(2, std::vector<PoseMetrics>(60));
  for (std::size_t v = 0; v < 2; ++v)
    for (std::size_t s = 0; s < 60; ++s) {
      PoseMetrics& m = timeline->values[v][s];
      m.volumeRatio = 1 - 0.05 * std::sin(0.1 * static_cast<double>(s + 7 * v));
      m.twistCollapse = 1 - 0.5 * std::sin(0.05 * static_cast<double>(s));
      m.areaChangeP95 = 0.1 * std::cos(0.2 * static_cast<double>(s));
      m.edgeDistortionMax = 0.2 * std::sin(0.3 * static_cast<double>(s + v));
    }
  gui::MetricsPlot plot;
  plot.setMetrics(timeline->metrics);
  plot.setTimeline(timeline);
  plot.resize(1200, 420);
  QImage image(1200, 420, QImage::Format_RGB32);
  int i = 0;
  for (auto _ : state) {
    plot.setTime(4.0 * (i++ % 100) / 99.0);
    plot.render(&image);
  }
}

void BM_MetricsSample(benchmark::State& state, const std::string& deformer) {
  Fixture* f = fixture();
  if (!f) return state.SkipWithError("context-aware or the plugins are missing");
  Session& s = session(*f, deformer);
  const Character& c = s.character();
  const PoseMeter meter(c.mesh, false);
  Eigen::MatrixXd V;
  int i = 0;
  for (auto _ : state) {
    const SkeletonPose pose =
        forwardKinematics(c.skeleton, c.animation->sample(f->duration * (i++ % 30) / 29.0, f->duration));
    s.deform(pose, V);
    PoseMetrics m = meter(V, &V);
    m.twistCollapse = boneTwistCollapse(c.skeleton, c.mesh.V, V, pose, 3);
    benchmark::DoNotOptimize(m);
  }
}

void BM_ViewerGizmo(benchmark::State& state) {
  Fixture* f = fixture();
  if (!f) return state.SkipWithError("context-aware or the plugins are missing");
  const Character& c = f->lbs->character();
  // A camera looking at the character from 3 of its sizes, as a view frames it.
  const Eigen::Vector3d lo = c.mesh.V.colwise().minCoeff(), hi = c.mesh.V.colwise().maxCoeff();
  const Eigen::Vector3d middle = 0.5 * (lo + hi);
  const float size = static_cast<float>((hi - lo).norm());
  QMatrix4x4 m;
  m.perspective(35.0f, 800.0f / 600.0f, 0.01f * size, 10.0f * size);
  m.lookAt(QVector3D(float(middle.x()), float(middle.y()), float(middle.z()) + 3 * size),
           QVector3D(float(middle.x()), float(middle.y()), float(middle.z())), QVector3D(0, 1, 0));
  const gui::Projector project = [&](const Eigen::Vector3d& p) {
    const QVector3D ndc = m.map(QVector3D(float(p.x()), float(p.y()), float(p.z())));
    return QVector3D((ndc.x() + 1) * 400.0f, (1 - ndc.y()) * 300.0f, (ndc.z() + 1) * 0.5f);
  };
  QImage image(800, 600, QImage::Format_RGB32);
  int i = 0;
  for (auto _ : state) {
    const PoseParameters pose = c.animation->sample(f->duration * (i++ % 30) / 29.0, f->duration);
    const gui::GizmoRings g = gui::gizmoRings(c.skeleton, forwardKinematics(c.skeleton, pose), 3, {20, 10, 5});
    const double radius = gui::gizmoWorldRadius(g, project, Eigen::Vector3d::UnitX());
    benchmark::DoNotOptimize(gui::gizmoRingAt(g, project, radius, QPointF(400, 300)));
    QPainter painter(&image);
    gui::paintGizmo(painter, g, project, radius, 1);
  }
}

void BM_ViewerKeyedClip(benchmark::State& state) {
  Fixture* f = fixture();
  if (!f) return state.SkipWithError("context-aware or the plugins are missing");
  const Character& c = f->lbs->character();
  const int K = c.skeleton.boneCount();
  KeyedClip keys;
  for (int l = 0; l < 10; ++l) {
    PoseKey key;
    key.time = 0.2 * l;
    for (int b = 0; b < K; ++b) key.bones.push_back({10.0 * l, 5.0 * b, -3.0 * l});
    keys.setKey(std::move(key));
  }
  const auto clip = keys.clip(c.skeleton);
  const std::vector<BoneRotation> hand(static_cast<std::size_t>(K), BoneRotation{15, 0, 0});
  int i = 0;
  for (auto _ : state) {
    PoseParameters p = keyedClipAt(*clip, 0.0, 1.8 * (i++ % 30) / 29.0);
    applyBoneRotations(c.skeleton, hand, p);
    benchmark::DoNotOptimize(p);
  }
}

const int registered = [] {
  using gui::ColorMode;
  const std::pair<const char*, ColorMode> modes[] = {{"shading", ColorMode::Shading},
                                                     {"weights", ColorMode::Weights},
                                                     {"bones", ColorMode::Bones},
                                                     {"difference", ColorMode::Difference},
                                                     {"area", ColorMode::Area},
                                                     {"edges", ColorMode::Edges},
                                                     {"signed", ColorMode::Signed},
                                                     {"weight-difference", ColorMode::WeightDifference},
                                                     {"weight-difference-all", ColorMode::WeightDifferenceAll},
                                                     {"texture", ColorMode::Texture},
                                                     {"checker", ColorMode::Checker}};
  for (const char* deformer : {"lbs", "dqs"})
    benchmark::RegisterBenchmark((std::string("BM_ViewerDeform/") + deformer).c_str(), BM_ViewerDeform, deformer)
        ->Unit(benchmark::kMillisecond);
  for (const auto& [name, mode] : modes)
    benchmark::RegisterBenchmark((std::string("BM_ViewerColors/") + name).c_str(), BM_ViewerColors, mode)
        ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_ViewerFill", BM_ViewerFill)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_ViewerCrossSection", BM_ViewerCrossSection)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_ViewerTextureCoordinates", BM_ViewerTextureCoordinates)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_ViewerGizmo", BM_ViewerGizmo)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_ViewerKeyedClip", BM_ViewerKeyedClip)->Unit(benchmark::kMillisecond);
  for (const char* deformer : {"lbs", "dqs"})
    for (const auto& [name, mode] : modes)
      benchmark::RegisterBenchmark((std::string("BM_ViewerFrame/") + deformer + "/" + name).c_str(), BM_ViewerFrame,
                                   deformer, mode)
          ->Unit(benchmark::kMillisecond);
  for (const char* deformer : {"lbs", "dqs"})
    for (const auto& [name, mode] : modes)
      if (!gui::comparesWithReference(mode))  // needs a second view
        benchmark::RegisterBenchmark((std::string("BM_ViewerCompose/") + deformer + "/" + name).c_str(),
                                     BM_ViewerCompose, deformer, mode, false)
            ->Unit(benchmark::kMillisecond);
  for (const char* deformer : {"lbs", "dqs"})
    for (const auto& [name, mode] : modes)
      if (mode != ColorMode::Difference)
        benchmark::RegisterBenchmark((std::string("BM_ViewerComposeSlice/") + deformer + "/" + name).c_str(),
                                     BM_ViewerCompose, deformer, mode, true)
            ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_MetricsPlotPaint", BM_MetricsPlotPaint)->Unit(benchmark::kMillisecond);
  for (const char* deformer : {"lbs", "dqs"})
    benchmark::RegisterBenchmark((std::string("BM_MetricsSample/") + deformer).c_str(), BM_MetricsSample, deformer)
        ->Unit(benchmark::kMillisecond);
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
