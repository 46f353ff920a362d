// Drives the real viewer window on the default character under Xvfb: the
// pipeline sets up, frames render, side-by-side comparison shows two meshes, the
// parameter form follows the plugin's declaration, and bad input is reported.
#include <gtest/gtest.h>

#include <QApplication>
#include <QSurfaceFormat>

#include "main_window.h"
#include "parameter_form.h"

using namespace skinning;

namespace {

PluginManager& plugins() {
  static PluginManager manager;
  static bool loaded = false;
  if (!loaded) {
    manager.loadDefaultPaths();
    loaded = true;
  }
  return manager;
}

// Fraction of pixels that differ clearly from the background color.
double coverage(const QImage& image, int x0, int x1) {
  const QColor background = image.pixelColor(1, image.height() - 2);
  long covered = 0, total = 0;
  for (int y = 0; y < image.height(); y += 2)
    for (int x = x0; x < x1; x += 2, ++total) {
      const QColor c = image.pixelColor(x, y);
      if (std::abs(c.red() - background.red()) + std::abs(c.green() - background.green()) +
              std::abs(c.blue() - background.blue()) >
          40)
        ++covered;
    }
  return total ? static_cast<double>(covered) / total : 0.0;
}

gui::ViewerSettings defaults() {
  gui::ViewerSettings s;
  s.dataset = SKINNING_SOURCE_DATA_DIR "/default";
  s.deformer = MethodChoice{"rigid", {}};  // the example plugin: always built with the viewer
  return s;
}

}  // namespace

TEST(Viewer, RendersTheDefaultCharacter) {
  gui::MainWindow window(plugins(), defaults());
  window.resize(1000, 700);
  window.show();
  ASSERT_TRUE(window.waitUntilReady()) << window.lastError().toStdString();
  const QImage frame = window.renderAt(1.0);
  ASSERT_FALSE(frame.isNull());
  const double c = coverage(frame, 0, frame.width());
  EXPECT_GT(c, 0.03) << "the mesh should cover part of the view";
  EXPECT_LT(c, 0.9);
  // The animation moves the mesh: two times give different pictures.
  EXPECT_NE(window.renderAt(0.0), window.renderAt(window.duration() * 0.5));
}

TEST(Viewer, ComparesTwoDeformersSideBySide) {
  gui::ViewerSettings s = defaults();
  s.compare = MethodChoice{"rigid", {}};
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
  s.deformer = MethodChoice{"no-such-deformer", {}};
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

int main(int argc, char** argv) {
  QSurfaceFormat format;
  format.setVersion(3, 3);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  QSurfaceFormat::setDefaultFormat(format);
  QApplication app(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
