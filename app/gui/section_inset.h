#pragma once
// The 2-D inset of the slice plane (slice_plane.h): every view's section
// outline overlaid in the plane's 2-D coordinates, one color per view, the rest
// section dashed, with a readout line per view (section area as % of rest, twist
// collapse). FrameComposer fills a SectionInset per frame; the last view on
// screen draws it into its picture (MeshView::setInset), so screenshots and
// recordings show it.
#include <QColor>
#include <QRect>
#include <QString>
#include <utility>
#include <vector>

#include <Eigen/Core>

class QPainter;

namespace skinning::gui {

// The color of view i (0-based) in the inset and of its outline in 3-D: blue,
// red, green, purple.
QColor viewColor(int view);
// The rest section's dashed outline in the inset.
inline const QColor kRestSectionColor(70, 70, 70);

struct InsetCurve {
  Eigen::MatrixXd points;  // n x 2, the plane's 2-D coordinates
  bool closed = true;
  QColor color;
  bool dashed = false;
};

struct SectionInset {
  QString title;                                  // e.g. "section of bone 1 at 0.00 (rest dashed)"
  std::vector<InsetCurve> curves;                 // drawn in order, scaled together to fit
  std::vector<std::pair<QString, QColor>> lines;  // readouts under the plot
  bool empty() const { return curves.empty() && lines.empty(); }
};

// The inset's size in a view of `size` pixels: a square plot of a third of the
// view's smaller side (within [120, 240] pixels) under the title, the readout
// lines under it, as wide as the widest line (at most 3/5 of the view's width).
QSize insetSize(const SectionInset& inset, const QSize& size);
void paintSectionInset(QPainter& painter, const QRect& box, const SectionInset& inset);

}  // namespace skinning::gui
