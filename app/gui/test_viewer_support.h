#pragma once
// What the two halves of test_viewer share: test_viewer.cpp drives the window in
// process, test_viewer_command_line.cpp runs the skinning-viewer binary.
#include <QColor>
#include <QImage>
#include <QRect>
#include <algorithm>
#include <cstdlib>

#include "skinning/plugin/plugin_manager.h"

// The default plugins, loaded once (test_viewer.cpp).
skinning::PluginManager& plugins();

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

// Pixels whose color is within `tolerance` (sum of channel differences) of `color`.
inline int pixelsNear(const QImage& image, const QRect& area, const QColor& color, int tolerance = 30) {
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
