// The texture and checker color modes, framing on load and the per-view skeleton, checked on rendered pixels
// under Xvfb: CesiumMan (Khronos sample, CC BY 4.0, ../shared/data/gltf/CesiumMan), the hand and data/default.
#include <gtest/gtest.h>

#include <QComboBox>
#include <QSpinBox>
#include <QStandardItemModel>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "character_surface.h"
#include "experiment.h"
#include "frame_composer.h"
#include "main_window.h"
#include "mesh_view.h"
#include "skinning/animation.h"
#include "skinning/mesh.h"
#include "skinning/session.h"
#include "test_viewer_support.h"

using namespace skinning;
namespace fs = std::filesystem;

namespace {

PluginManager& surfacePlugins() { return loadedPlugins(); }

const std::string kShared = SKINNING_SOURCE_DATA_DIR "/../../shared/data";
std::string cesiumMan() { return kShared + "/gltf/CesiumMan/CesiumMan.glb"; }

#define REQUIRE_FILE(path) \
  if (!fs::exists(path)) GTEST_SKIP() << (path) << " not found (is ../shared beside the checkout?)"

gui::ViewerSettings cesiumSettings(const QString& mode) {
  gui::ViewerSettings s;
  s.dataset = QString::fromStdString(cesiumMan());
  s.views.front().deformer = MethodChoice{"lbs", {}};
  s.colorMode = mode;
  s.poseSource = "rest";
  s.showSkeleton = false;
  return s;
}

void showWindow(gui::MainWindow& window) {
  window.resize(1300, 800);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
}

double luminance(const QColor& c) { return 0.2126 * c.redF() + 0.7152 * c.greenF() + 0.0722 * c.blueF(); }

// Vertices of V (as view `view` shows it) that face the camera (every incident triangle's projection is wound
// front-facing), project inside the image, are not behind a vertex of another surface near their pixel, and do
// not share their position with another vertex (a UV seam). Output: their pixels, in `pixels`.
std::vector<int> visibleVertices(const gui::MeshView& view, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                 const QSize& size, std::vector<QPoint>& pixels) {
  const Eigen::Index n = V.rows();
  std::vector<QVector3D> s(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) s[static_cast<std::size_t>(i)] = view.project(V.row(i).transpose());
  std::vector<int> front(static_cast<std::size_t>(n), 1), faces(static_cast<std::size_t>(n), 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const QVector3D a = s[static_cast<std::size_t>(F(f, 0))], b = s[static_cast<std::size_t>(F(f, 1))],
                    c = s[static_cast<std::size_t>(F(f, 2))];
    // Pixel rows grow downwards: a counter-clockwise triangle seen from the front has a negative area here.
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    for (int k = 0; k < 3; ++k) {
      ++faces[static_cast<std::size_t>(F(f, k))];
      if (!(area < -4.0)) front[static_cast<std::size_t>(F(f, k))] = 0;  // edge-on or back-facing
    }
  }
  std::vector<int> out;
  pixels.clear();
  for (Eigen::Index i = 0; i < n; ++i) {
    const QVector3D& p = s[static_cast<std::size_t>(i)];
    if (!front[static_cast<std::size_t>(i)] || faces[static_cast<std::size_t>(i)] == 0) continue;
    if (p.x() < 4 || p.y() < 4 || p.x() > size.width() - 5 || p.y() > size.height() - 5) continue;
    bool hidden = false;
    for (Eigen::Index j = 0; j < n && !hidden; ++j)
      if (j != i && (V.row(i) - V.row(j)).squaredNorm() == 0) hidden = true;  // a seam: which side shows is undecided
    // Occluded: a triangle not around the vertex covers its pixel (and 2 px around it) nearer to the camera
    // (window depth is linear across a projected triangle).
    for (Eigen::Index f = 0; f < F.rows() && !hidden; ++f) {
      if (F(f, 0) == i || F(f, 1) == i || F(f, 2) == i) continue;
      const QVector3D a = s[static_cast<std::size_t>(F(f, 0))], b = s[static_cast<std::size_t>(F(f, 1))],
                      c = s[static_cast<std::size_t>(F(f, 2))];
      const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
      if (std::abs(area) < 1e-9) continue;
      for (int dy = -2; dy <= 2 && !hidden; dy += 2)
        for (int dx = -2; dx <= 2 && !hidden; dx += 2) {
          const double x = p.x() + dx, y = p.y() + dy;
          const double wa = ((b.x() - x) * (c.y() - y) - (b.y() - y) * (c.x() - x)) / area;
          const double wb = ((c.x() - x) * (a.y() - y) - (c.y() - y) * (a.x() - x)) / area;
          const double wc = 1 - wa - wb;
          if (wa < 0 || wb < 0 || wc < 0) continue;
          if (wa * a.z() + wb * b.z() + wc * c.z() < p.z() - 1e-4) hidden = true;
        }
    }
    if (hidden) continue;
    out.push_back(static_cast<int>(i));
    pixels.emplace_back(static_cast<int>(std::lround(p.x() - 0.5)), static_cast<int>(std::lround(p.y() - 0.5)));
  }
  return out;
}

// The view's picture at its widget size (so project() matches its pixels) in color mode `mode`.
QImage viewPicture(gui::MainWindow& window, const QString& mode, double time = 0.0) {
  window.findChild<QComboBox*>("color")->setCurrentText(mode);
  window.renderAt(time);
  gui::MeshView* view = window.view(0);
  return view->render(view->size());
}

}  // namespace

// The checkerboard: at a visible vertex, the pixel has the light or the dark square's color (lit as the shading
// mode lights that pixel), by the parity of floor(u s) + floor(v s) of the vertex's texture coordinates.
TEST(ViewerSurface, CheckerAlternatesByTheParityOfTheVertexsUvSquare) {
  REQUIRE_FILE(cesiumMan());
  gui::ViewerSettings s = cesiumSettings("checker");
  s.checkerScale = 8;
  // Standing at t = 0.9 s (its rest pose lies along the view axis), skinned by the file's own weights with LBS,
  // recomputed below.
  s.poseSource = "animation";
  s.time = 0.9;
  s.views.front().solver = MethodChoice{"file", {}};
  gui::MainWindow window(surfacePlugins(), s);
  showWindow(window);
  EXPECT_EQ(window.findChild<QSpinBox*>("checkerScale")->value(), 8);
  const QImage checker = viewPicture(window, "checker", 0.9);
  const QImage shading = viewPicture(window, "shading", 0.9);
  const Character c = loadCharacter(surfacePlugins().registry(), cesiumMan(), "");
  ASSERT_TRUE(c.textureCoordinates.has_value());
  ASSERT_TRUE(c.weights.has_value());
  const Eigen::MatrixXd& uv = *c.textureCoordinates;
  // LBS at the window's pose: v' = sum_k w_k (A_k v + t_k).
  const SkeletonPose pose = forwardKinematics(c.skeleton, c.animation->sample(0.9, window.duration()));
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(c.mesh.vertexCount(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < c.skeleton.boneCount(); ++k)
      if (const double w = (*c.weights)(i, k); w != 0) {
        const auto& A = pose.affine[static_cast<std::size_t>(k)];
        V.row(i) += w * (A.leftCols<3>() * c.mesh.V.row(i).transpose() + A.col(3)).transpose();
      }
  std::vector<QPoint> pixels;
  const std::vector<int> visible = visibleVertices(*window.view(0), V, c.mesh.F, checker.size(), pixels);
  ASSERT_GT(visible.size(), 40u);
  const double lightLum =
      0.2126 * gui::kCheckerLight[0] + 0.7152 * gui::kCheckerLight[1] + 0.0722 * gui::kCheckerLight[2];
  const double darkLum = 0.2126 * gui::kCheckerDark[0] + 0.7152 * gui::kCheckerDark[1] + 0.0722 * gui::kCheckerDark[2];
  const double threshold = 0.5 * (lightLum + darkLum) / 0.8;  // the shading mode's grey is 0.8
  int tested[2] = {0, 0}, right[2] = {0, 0};
  for (std::size_t k = 0; k < visible.size(); ++k) {
    const int i = visible[k];
    const double su = uv(i, 0) * 8, sv = uv(i, 1) * 8;
    const double fu = su - std::floor(su), fv = sv - std::floor(sv);
    if (fu < 0.25 || fu > 0.75 || fv < 0.25 || fv > 0.75) continue;  // away from the squares' edges
    const double lit = luminance(shading.pixelColor(pixels[k]));
    if (lit < 0.35) continue;  // a dim pixel: too little light to tell the classes apart
    const int parity = static_cast<int>(std::floor(su) + std::floor(sv)) & 1;  // 0: light
    const double ratio = luminance(checker.pixelColor(pixels[k])) / lit;
    ++tested[parity];
    const bool ok = parity == 0 ? ratio > threshold : ratio < threshold;
    right[parity] += ok;
    if (!ok)
      std::cout << "  vertex " << i << " uv " << uv(i, 0) << ", " << uv(i, 1) << " pixel " << pixels[k].x() << ","
                << pixels[k].y() << " ratio " << ratio << " lit " << lit << "\n";
  }
  ASSERT_GE(tested[0], 8) << "light squares tested";
  ASSERT_GE(tested[1], 8) << "dark squares tested";
  EXPECT_GE(right[0], 0.85 * tested[0]) << right[0] << " of " << tested[0] << " light squares";
  EXPECT_GE(right[1], 0.85 * tested[1]) << right[1] << " of " << tested[1] << " dark squares";
}

// The texture: at a visible vertex, the pixel is the texel at the vertex's (u, v) (row v * height from the top),
// lit as the shading mode lights that pixel, within a lighting and filtering tolerance.
TEST(ViewerSurface, TextureShowsTheTexelAtEachVertexsUv) {
  REQUIRE_FILE(cesiumMan());
  gui::MainWindow window(surfacePlugins(), cesiumSettings("texture"));
  showWindow(window);
  const QImage textured = viewPicture(window, "texture");
  const QImage shading = viewPicture(window, "shading");
  const Character c = loadCharacter(surfacePlugins().registry(), cesiumMan(), "");
  const gui::CharacterSurface surface = gui::characterSurface(c, "CesiumMan.glb");
  ASSERT_TRUE(surface.textureProblem.isEmpty()) << surface.textureProblem.toStdString();
  const QImage& texture = surface.texture;
  EXPECT_EQ(texture.size(), QSize(1024, 1024)) << "the JPEG's own size (its SOF marker)";
  const Eigen::MatrixXd& uv = *c.textureCoordinates;
  std::vector<QPoint> pixels;
  const std::vector<int> visible = visibleVertices(*window.view(0), c.mesh.V, c.mesh.F, textured.size(), pixels);
  int tested = 0, matched = 0, mirrored = 0;
  for (std::size_t k = 0; k < visible.size(); ++k) {
    const int i = visible[k];
    const double lit = luminance(shading.pixelColor(pixels[k])) / 0.8;  // the lighting factor at the pixel
    if (lit < 0.5) continue;
    // The texel's neighbourhood, 9 x 9: only where the texture is nearly uniform (filtering blurs edges).
    auto mean = [&](double v, double& spread) {
      const int x = static_cast<int>(uv(i, 0) * texture.width()), y = static_cast<int>(v * texture.height());
      double sum[3] = {0, 0, 0}, lo = 1, hi = 0;
      for (int dy = -4; dy <= 4; ++dy)
        for (int dx = -4; dx <= 4; ++dx) {
          const QColor t = texture.pixelColor(std::clamp(x + dx, 0, texture.width() - 1),
                                              std::clamp(y + dy, 0, texture.height() - 1));
          sum[0] += t.redF(), sum[1] += t.greenF(), sum[2] += t.blueF();
          lo = std::min(lo, luminance(t)), hi = std::max(hi, luminance(t));
        }
      spread = hi - lo;
      return QColor::fromRgbF(float(sum[0] / 81), float(sum[1] / 81), float(sum[2] / 81));
    };
    double spread = 0, spreadMirrored = 0;
    const QColor texel = mean(uv(i, 1), spread);
    const QColor upsideDown = mean(1 - uv(i, 1), spreadMirrored);
    if (spread > 0.08) continue;
    const QColor pixel = textured.pixelColor(pixels[k]);
    auto near = [&](const QColor& t) {
      return std::abs(pixel.redF() - lit * t.redF()) < 0.1 && std::abs(pixel.greenF() - lit * t.greenF()) < 0.1 &&
             std::abs(pixel.blueF() - lit * t.blueF()) < 0.1;
    };
    ++tested;
    matched += near(texel);
    mirrored += spreadMirrored < 0.08 && near(upsideDown) && !near(texel);
  }
  ASSERT_GE(tested, 20);
  EXPECT_GE(matched, 0.85 * tested) << matched << " of " << tested << " (" << mirrored << " match the flipped image)";
}

// Without texture coordinates the modes are refused: the list's entries are disabled, their tooltips say why and
// name the character, and a mode asked for falls back to shading with a message in the log.
TEST(ViewerSurface, ModesWithoutTextureCoordinatesAreDisabledWithTheReason) {
  gui::ViewerSettings s;
  s.dataset = SKINNING_SOURCE_DATA_DIR "/default";
  s.views.front().deformer = MethodChoice{"rigid", {}};
  s.colorMode = "checker";
  gui::MainWindow window(surfacePlugins(), s);
  showWindow(window);
  auto* combo = window.findChild<QComboBox*>("color");
  EXPECT_EQ(combo->currentText(), "shading");
  for (const QString& mode : {QString("texture"), QString("checker")}) {
    const int index = combo->findText(mode);
    ASSERT_GE(index, 0);
    const auto* model = qobject_cast<QStandardItemModel*>(combo->model());
    ASSERT_NE(model, nullptr);
    EXPECT_FALSE(model->item(index)->isEnabled()) << mode.toStdString();
    EXPECT_TRUE(model->item(index)->toolTip().contains("default has no texture coordinates"))
        << model->item(index)->toolTip().toStdString();
  }
}

// Framing on load: the mesh's pixels span at least 70% of the view's width or height (non-background pixels),
// for CesiumMan at t = 0.9 s, the hand and data/default: a screenshot's framing (the frame shown); and the window's
// (what playback and recordings use) over 8 instants of the animation: the union of the mesh's pixels fills 70%, and
// no mesh pixel touches the view's edge (the character stays in view while it plays).
TEST(ViewerSurface, ALoadedCharacterFillsItsView) {
  std::vector<std::pair<std::string, double>> cases = {
      {cesiumMan(), 0.9}, {kShared + "/hand", 0.0}, {SKINNING_SOURCE_DATA_DIR "/default", 0.0}};
  const QSize size(800, 800);
  for (const auto& [dataset, time] : cases) {
    SCOPED_TRACE(dataset);
    if (!fs::exists(dataset)) continue;
    gui::ViewerSettings s;
    s.dataset = QString::fromStdString(dataset);
    s.views.front().deformer = MethodChoice{"lbs", {}};
    s.showSkeleton = false;
    s.time = time;
    gui::MainWindow window(surfacePlugins(), s);
    showWindow(window);
    // The mesh's pixel box in the scene (x0, y0, x1, y1), grown into `box`; false when it touches the scene's edge.
    auto grow = [&](const QImage& image, QRect& box) {
      const QRect scene = window.view(0)->sceneRect(size);
      const QColor background = image.pixelColor(1, image.height() - 2);
      bool inside = true;
      for (int y = scene.top(); y <= scene.bottom(); ++y)
        for (int x = scene.left(); x <= scene.right(); ++x) {
          const QColor c = image.pixelColor(x, y);
          if (std::abs(c.red() - background.red()) + std::abs(c.green() - background.green()) +
                  std::abs(c.blue() - background.blue()) <=
              40)
            continue;
          box = box.united(QRect(x, y, 1, 1));
          if (x == scene.left() || x == scene.right() || y == scene.top() || y == scene.bottom()) inside = false;
        }
      return inside;
    };
    auto fill = [&](const QRect& box) {
      const QRect scene = window.view(0)->sceneRect(size);
      return std::max(double(box.width()) / scene.width(), double(box.height()) / scene.height());
    };
    QRect played;
    for (int k = 0; k < 8; ++k) {
      const QImage image = window.renderAt(window.duration() * k / 7.0, size);
      EXPECT_TRUE(grow(image, played)) << "the mesh leaves the view at t = " << window.duration() * k / 7.0;
    }
    EXPECT_GE(fill(played), 0.7) << "window framing over the animation: " << played.width() << " x " << played.height();
    window.renderAt(time, size);
    window.frameShownMeshes();
    QRect still;
    EXPECT_TRUE(grow(window.renderAt(time, size), still));
    EXPECT_GE(fill(still), 0.7) << "screenshot framing: " << still.width() << " x " << still.height();
  }
}

// The skeleton per view: view 1 full (the default style), view 2 "none": skeleton-colored pixels in view 1 only.
TEST(ViewerSurface, EachViewHasItsOwnSkeletonStyle) {
  gui::ViewerSettings s;
  s.dataset = SKINNING_SOURCE_DATA_DIR "/default";
  s.views.front().deformer = MethodChoice{"rigid", {}};
  s.views.push_back(s.views.front());
  s.skeletonStyle = "full";
  s.viewSkeletonStyles = {"default", "none"};
  s.poseSource = "rest";
  gui::MainWindow window(surfacePlugins(), s);
  showWindow(window);
  window.renderAt(0.0);
  auto skeletonPixels = [&](int i) {
    const QImage image = window.view(i)->render(QSize(500, 500));
    int count = 0;
    for (int y = 0; y < image.height(); ++y)
      for (int x = 0; x < image.width(); ++x) {
        const QColor c = image.pixelColor(x, y);
        // The bones' orange (0.95, 0.55, 0.1), lit: red well above green above blue.
        if (c.redF() > 0.3 && c.redF() > 1.45 * c.greenF() && c.greenF() > 2.2 * c.blueF()) ++count;
      }
    return count;
  };
  EXPECT_GT(skeletonPixels(0), 200);
  EXPECT_EQ(skeletonPixels(1), 0);
  // The per-view control shows it, and the experiment keeps it.
  EXPECT_EQ(window.findChild<QComboBox*>("view2Skeleton")->currentText(), "none");
  const gui::ViewerSettings saved = window.currentSettings();
  ASSERT_EQ(saved.viewSkeletonStyles.size(), 2u);
  EXPECT_EQ(saved.viewSkeletonStyles[1], "none");
  const std::string json = gui::experimentJson(saved);
  EXPECT_NE(json.find("view_skeletons"), std::string::npos) << json;
  const gui::ViewerSettings read = gui::settingsOf(parseExperimentFile(json, "saved.json", "."), "saved.json");
  ASSERT_EQ(read.viewSkeletonStyles.size(), 2u);
  EXPECT_EQ(read.viewSkeletonStyles[0], "default");
  EXPECT_EQ(read.viewSkeletonStyles[1], "none");
  const gui::SkeletonLook thin = gui::skeletonLook("thin", gui::ColorMode::Shading, 1);
  const gui::SkeletonLook translucent = gui::skeletonLook("translucent", gui::ColorMode::Shading, 1);
  EXPECT_TRUE(thin.thin);
  EXPECT_FALSE(translucent.thin);
  EXPECT_LT(translucent.alpha, 1.0f);
  EXPECT_FALSE(gui::skeletonLook("none", gui::ColorMode::Shading, 1).shown);
}
