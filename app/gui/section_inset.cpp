#include "section_inset.h"

#include <QFontMetrics>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>

namespace skinning::gui {

namespace {
constexpr int kPad = 6;
QFont insetFont() {
  QFont font("Sans");
  font.setPixelSize(12);
  return font;
}
}  // namespace

QColor viewColor(int view) {
  static const QColor colors[] = {QColor(20, 80, 200), QColor(220, 30, 30), QColor(20, 150, 50), QColor(150, 50, 190)};
  return colors[static_cast<std::size_t>(std::abs(view)) % 4];
}

QSize insetSize(const SectionInset& inset, const QSize& size) {
  const QFontMetrics metrics(insetFont());
  const int side = std::clamp(std::min(size.width(), size.height()) / 3, 120, 240);
  // Room for the text as measured here, with slack for a paint device of another resolution.
  int width = std::max(side, metrics.horizontalAdvance(inset.title) + 3 * kPad);
  for (const auto& line : inset.lines) width = std::max(width, metrics.horizontalAdvance(line.first) + 3 * kPad);
  const auto lines = static_cast<int>(inset.lines.size());
  return {std::min(width, std::max(side, size.width() * 3 / 5)),
          kPad + metrics.height() + side + lines * metrics.height() + kPad};
}

void paintSectionInset(QPainter& painter, const QRect& box, const SectionInset& inset) {
  painter.save();
  painter.setRenderHint(QPainter::Antialiasing);
  painter.setFont(insetFont());
  const QFontMetrics metrics(painter.font());
  painter.setPen(QPen(QColor(120, 120, 120), 1));
  painter.setBrush(QColor(255, 255, 255, 245));
  painter.drawRect(box);
  painter.setBrush(Qt::NoBrush);
  painter.setPen(QColor(40, 40, 40));
  painter.drawText(QRect(box.left() + kPad, box.top() + kPad, box.width() - 2 * kPad, metrics.height()),
                   Qt::AlignLeft | Qt::AlignVCenter,
                   metrics.elidedText(inset.title, Qt::ElideRight, box.width() - 2 * kPad));
  const auto lines = static_cast<int>(inset.lines.size());
  const int side = box.height() - 2 * kPad - (1 + lines) * metrics.height();
  const QRect plot(box.left() + (box.width() - side) / 2, box.top() + kPad + metrics.height(), side, side);

  // One scale for every curve, centered on the plane's origin (where it meets the bone).
  double extent = 0;
  for (const InsetCurve& curve : inset.curves)
    if (curve.points.size()) extent = std::max(extent, curve.points.cwiseAbs().maxCoeff());
  const double scale = extent > 0 ? 0.5 * plot.width() / (1.08 * extent) : 1.0;
  const QPointF center = QRectF(plot).center();
  auto toPixel = [&](double x, double y) { return QPointF(center.x() + scale * x, center.y() - scale * y); };
  painter.setPen(QPen(QColor(190, 190, 190), 1));
  painter.drawLine(toPixel(0, 0) + QPointF(-5, 0), toPixel(0, 0) + QPointF(5, 0));
  painter.drawLine(toPixel(0, 0) + QPointF(0, -5), toPixel(0, 0) + QPointF(0, 5));
  std::vector<const InsetCurve*> order;  // solid curves first, dashed ones over them
  for (const InsetCurve& curve : inset.curves)
    if (!curve.dashed) order.push_back(&curve);
  for (const InsetCurve& curve : inset.curves)
    if (curve.dashed) order.push_back(&curve);
  for (const InsetCurve* each : order) {
    const InsetCurve& curve = *each;
    if (curve.points.rows() < 2) continue;
    QPainterPath path(toPixel(curve.points(0, 0), curve.points(0, 1)));
    for (Eigen::Index i = 1; i < curve.points.rows(); ++i) path.lineTo(toPixel(curve.points(i, 0), curve.points(i, 1)));
    if (curve.closed) path.closeSubpath();
    QPen pen(curve.color, curve.dashed ? 1.5 : 2.5);  // a cosmetic width in pixels
    if (curve.dashed) pen.setStyle(Qt::DashLine);
    pen.setJoinStyle(Qt::RoundJoin);
    painter.setPen(pen);
    painter.drawPath(path);
  }
  int y = plot.bottom() + 1;
  for (const auto& [text, color] : inset.lines) {
    painter.setPen(color);
    painter.drawText(QRect(box.left() + kPad, y, box.width() - 2 * kPad, metrics.height()),
                     Qt::AlignLeft | Qt::AlignVCenter,
                     metrics.elidedText(text, Qt::ElideRight, box.width() - 2 * kPad));
    y += metrics.height();
  }
  painter.restore();
}

}  // namespace skinning::gui
