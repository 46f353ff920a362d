#pragma once
// What the two halves of test_viewer share: test_viewer.cpp drives the window in
// process, test_viewer_command_line.cpp runs the skinning-viewer binary.
#include <QColor>
#include <QImage>
#include <cstdlib>

#include "skinning/plugin/plugin_manager.h"

// The build's plugins, loaded once for the whole test executable.
inline skinning::PluginManager& loadedPlugins() {
  static skinning::PluginManager manager;
  static bool loaded = false;
  if (!loaded) {
    manager.loadDefaultPaths();
    loaded = true;
  }
  return manager;
}

// Fraction of pixels that differ clearly from the background color.
inline double coverage(const QImage& image, int x0, int x1) {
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
