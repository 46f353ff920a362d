#include "mesh_view.h"

#include <QMouseEvent>
#include <QOpenGLFramebufferObject>
#include <QOpenGLPaintDevice>
#include <QPainter>
#include <QWheelEvent>
#include <chrono>
#include <cmath>

namespace skinning::gui {

namespace {
constexpr double kHalfFieldOfView = 17.5;  // degrees, across the narrower side
}  // namespace

void OrbitCamera::frame(const Eigen::Vector3d& center, double radius) {
  state_.center = center;
  radius_ = std::max(radius, 1e-9);
  // The bounding sphere fits the field of view with a margin.
  state_.distance = radius_ / std::sin(kHalfFieldOfView * M_PI / 180.0);
  emit changed();
}

QMatrix4x4 OrbitCamera::view() const {
  QMatrix4x4 m;
  m.translate(0, 0, static_cast<float>(-state_.distance));
  m.rotate(static_cast<float>(state_.pitch), 1, 0, 0);
  m.rotate(static_cast<float>(state_.yaw), 0, 1, 0);
  const Eigen::Vector3d& c = state_.center;
  m.translate(static_cast<float>(-c.x()), static_cast<float>(-c.y()), static_cast<float>(-c.z()));
  return m;
}

QMatrix4x4 OrbitCamera::projection(double aspect) const {
  QMatrix4x4 m;
  const double tanHalf = std::tan(kHalfFieldOfView * M_PI / 180.0);
  const float nearPlane = static_cast<float>(std::max(0.02 * radius_, state_.distance - 10 * radius_));
  const float farPlane = static_cast<float>(state_.distance + 10 * radius_);
  if (state_.orthographic) {
    // The same visible extent at the target as the perspective view.
    const double halfHeight = state_.distance * tanHalf / std::min(1.0, aspect);
    m.ortho(static_cast<float>(-halfHeight * aspect), static_cast<float>(halfHeight * aspect),
            static_cast<float>(-halfHeight), static_cast<float>(halfHeight), 0.02f * static_cast<float>(radius_),
            farPlane);
    return m;
  }
  const double fovy = aspect >= 1.0 ? 2 * kHalfFieldOfView : 2.0 * std::atan(tanHalf / aspect) * 180.0 / M_PI;
  m.perspective(static_cast<float>(fovy), static_cast<float>(aspect), std::min(nearPlane, 0.02f * float(radius_)),
                farPlane);
  return m;
}

void OrbitCamera::rotate(double dx, double dy) {
  state_.yaw += dx;
  state_.pitch = std::clamp(state_.pitch + dy, -89.0, 89.0);
  emit changed();
}

void OrbitCamera::zoom(double factor) {
  state_.distance = std::clamp(state_.distance * factor, 0.05 * radius_, 50 * radius_);
  emit changed();
}

void OrbitCamera::pan(double dxFraction, double dyFraction) {
  // Screen axes in world coordinates: the rows of the view rotation.
  const QMatrix4x4 v = view();
  const Eigen::Vector3d right(v(0, 0), v(0, 1), v(0, 2)), up(v(1, 0), v(1, 1), v(1, 2));
  const double height = 2 * state_.distance * std::tan(kHalfFieldOfView * M_PI / 180.0);
  state_.center -= height * (dxFraction * right - dyFraction * up);
  emit changed();
}

void OrbitCamera::setAngles(double yaw, double pitch) {
  state_.yaw = yaw;
  state_.pitch = std::clamp(pitch, -89.0, 89.0);
  emit changed();
}

void OrbitCamera::setOrthographic(bool on) {
  state_.orthographic = on;
  emit changed();
}

void OrbitCamera::setState(const CameraState& state) {
  state_ = state;
  state_.pitch = std::clamp(state_.pitch, -89.0, 89.0);
  if (!(state_.distance > 0)) state_.distance = radius_ / std::sin(kHalfFieldOfView * M_PI / 180.0);
  emit changed();
}

namespace {
const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 color;
uniform mat4 modelView;
uniform mat4 projection;
out vec3 viewNormal;
out vec3 viewPosition;
out vec3 vertexColor;
void main() {
  viewNormal = mat3(modelView) * normal;
  vec4 p = modelView * vec4(position, 1.0);
  viewPosition = p.xyz;
  vertexColor = color;
  gl_Position = projection * p;
})";
const char* kFragmentShader = R"(#version 330 core
in vec3 viewNormal;
in vec3 viewPosition;
in vec3 vertexColor;
uniform int flatShading;
uniform vec4 overrideColor;   // alpha > 0: this color (wireframe, overlay) instead of the vertex colors
uniform int unlit;
out vec4 fragment;
void main() {
  vec3 n = flatShading == 1 ? normalize(cross(dFdx(viewPosition), dFdy(viewPosition))) : normalize(viewNormal);
  float diffuse = abs(n.z);            // headlight, two-sided
  vec3 base = overrideColor.a > 0.0 ? overrideColor.rgb : vertexColor;
  float alpha = overrideColor.a > 0.0 ? overrideColor.a : 1.0;
  fragment = vec4(unlit == 1 ? base : base * (0.25 + 0.75 * diffuse), alpha);
})";
}  // namespace

MeshView::MeshView(OrbitCamera* camera, QWidget* parent) : QOpenGLWidget(parent), camera_(camera) {
  setMinimumSize(200, 200);
  connect(camera_, &OrbitCamera::changed, this, qOverload<>(&QWidget::update));
}

MeshView::~MeshView() {
  if (!initialized_) return;
  makeCurrent();
  for (Buffers* b : {&mesh_, &skeleton_, &overlay_}) {
    b->vertices.destroy();
    b->indices.destroy();
    b->vao.destroy();
  }
  doneCurrent();
}

void MeshView::fill(Buffers& b, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd* C,
                    const Eigen::Vector3f& uniformColor) {
  fillVertexBuffer(V, F, C, uniformColor, b.cpu);
  b.dirty = true;
}

void MeshView::setMesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& C) {
  fill(mesh_, V, F, &C, Eigen::Vector3f(0.8f, 0.8f, 0.8f));
  update();
}

void MeshView::setSkeleton(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& C) {
  fill(skeleton_, V, F, C.rows() == V.rows() && C.cols() == 3 ? &C : nullptr, Eigen::Vector3f(0.95f, 0.55f, 0.1f));
  update();
}

void MeshView::setOverlay(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const QColor& color) {
  fill(overlay_, V, V.rows() ? F : Eigen::MatrixXi(0, 3), nullptr, Eigen::Vector3f(0.5f, 0.5f, 0.5f));
  overlayColor_ = color;
  update();
}

void MeshView::setCaption(const QString& caption, const QColor& color) {
  caption_ = caption;
  captionColor_ = color;
  update();
}

void MeshView::setLegend(const Legend& legend) {
  legend_ = legend;
  update();
}

void MeshView::setRenderOptions(const RenderOptions& options) {
  options_ = options;
  update();
}

void MeshView::initializeGL() {
  initializeOpenGLFunctions();
  program_.addShaderFromSourceCode(QOpenGLShader::Vertex, kVertexShader);
  program_.addShaderFromSourceCode(QOpenGLShader::Fragment, kFragmentShader);
  program_.link();
  for (Buffers* b : {&mesh_, &skeleton_, &overlay_}) {
    b->vao.create();
    b->vertices.create();
    b->indices.create();
    b->vao.bind();
    b->vertices.bind();
    b->indices.bind();
    for (int attribute = 0; attribute < 3; ++attribute) {
      glEnableVertexAttribArray(attribute);
      glVertexAttribPointer(attribute, 3, GL_FLOAT, GL_FALSE, 9 * sizeof(float),
                            reinterpret_cast<void*>(static_cast<std::uintptr_t>(attribute * 3 * sizeof(float))));
    }
    b->vao.release();
  }
  initialized_ = true;
}

void MeshView::upload(Buffers& b) {
  if (!b.dirty) return;
  b.vertices.bind();
  b.vertices.allocate(b.cpu.data.data(), static_cast<int>(b.cpu.data.size() * sizeof(float)));
  b.indices.bind();
  b.indices.allocate(b.cpu.triangles.data(), static_cast<int>(b.cpu.triangles.size() * sizeof(unsigned)));
  b.indexCount = static_cast<int>(b.cpu.triangles.size());
  b.dirty = false;
}

void MeshView::draw(Buffers& b) {
  b.vao.bind();
  upload(b);
  if (b.indexCount > 0) glDrawElements(GL_TRIANGLES, b.indexCount, GL_UNSIGNED_INT, nullptr);
  b.vao.release();
}

void MeshView::paintScene(int width, int height) {
  glViewport(0, 0, width, height);
  glClearColor(0.96f, 0.96f, 0.97f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  program_.bind();
  program_.setUniformValue("modelView", camera_->view());
  program_.setUniformValue("projection", camera_->projection(width / std::max(1.0, double(height))));
  program_.setUniformValue("flatShading", options_.flat ? 1 : 0);
  program_.setUniformValue("overrideColor", QVector4D(0, 0, 0, 0));
  program_.setUniformValue("unlit", 0);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  if (options_.wireframe) {
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 1.0f);
  }
  draw(mesh_);
  glDisable(GL_POLYGON_OFFSET_FILL);
  if (options_.wireframe) {
    glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    program_.setUniformValue("overrideColor", QVector4D(0.15f, 0.15f, 0.2f, 1.0f));
    program_.setUniformValue("unlit", 1);
    draw(mesh_);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    program_.setUniformValue("unlit", 0);
  }
  if (overlay_.indexCount > 0 || overlay_.dirty) {
    // The second result, translucent, without writing depth (the first stays visible through it).
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glDepthFunc(GL_LEQUAL);  // where both results coincide the tint shows too
    program_.setUniformValue("overrideColor",
                             QVector4D(overlayColor_.redF(), overlayColor_.greenF(), overlayColor_.blueF(), 0.45f));
    draw(overlay_);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  program_.setUniformValue("overrideColor", QVector4D(0, 0, 0, 0));
  program_.setUniformValue("flatShading", 0);
  // On top: the skeleton is always visible, drawn over the mesh with its own depth order.
  if (options_.skeletonOnTop) glClear(GL_DEPTH_BUFFER_BIT);
  draw(skeleton_);
  program_.release();
}

void MeshView::paintOverlayText(QPainter& painter, const QRect& area) {
  painter.setRenderHint(QPainter::Antialiasing);
  painter.setRenderHint(QPainter::TextAntialiasing);
  QFont font("Sans");
  font.setPixelSize(13);
  painter.setFont(font);
  if (!caption_.isEmpty()) {
    painter.setPen(captionColor_);
    painter.drawText(area.adjusted(10, 8, -10, -8), Qt::AlignTop | Qt::AlignLeft | Qt::TextWordWrap, caption_);
  }
  if (legend_.empty()) return;
  const QFontMetrics metrics(font);
  if (!legend_.colors.empty()) {
    // A vertical bar at the right edge: hi at the top, lo at the bottom, the title above.
    const int barWidth = 14, barHeight = std::max(60, area.height() * 2 / 5);
    const int labelWidth = metrics.horizontalAdvance("-0.0000e+00");
    const int x = area.right() - 12 - labelWidth - barWidth, y = area.top() + (area.height() - barHeight) / 2;
    const int n = static_cast<int>(legend_.colors.size());
    for (int i = 0; i < barHeight; ++i) {
      const int index = std::clamp((barHeight - 1 - i) * n / barHeight, 0, n - 1);
      painter.fillRect(QRect(x, y + i, barWidth, 1), legend_.colors[static_cast<std::size_t>(index)]);
    }
    painter.setPen(QColor(40, 40, 40));
    painter.drawRect(QRect(x, y, barWidth, barHeight));
    auto label = [&](double value, int atY) {
      painter.drawText(QRect(x + barWidth + 4, atY - 9, labelWidth + 8, 18), Qt::AlignLeft | Qt::AlignVCenter,
                       QString::number(value, 'g', 3));
    };
    label(legend_.hi, y);
    label(0.5 * (legend_.lo + legend_.hi), y + barHeight / 2);
    label(legend_.lo, y + barHeight);
    const QRect titleBox(area.left() + 10, y - 10 - 2 * metrics.height(), area.width() - 20, 2 * metrics.height() + 4);
    painter.drawText(titleBox, Qt::AlignRight | Qt::AlignBottom | Qt::TextWordWrap, legend_.title);
  }
  if (!legend_.swatches.empty()) {
    // Labeled swatches along the bottom edge (bone colors and numbers).
    const int box = 11, cell = box + 6 + metrics.horizontalAdvance("000");
    const int columns = std::max(1, (area.width() - 20) / cell);
    const int shown = std::min<int>(static_cast<int>(legend_.swatches.size()), columns * 3);
    const int rows = (shown + columns - 1) / columns;
    int y = area.bottom() - 8 - rows * (box + 5);
    painter.setPen(QColor(40, 40, 40));
    painter.drawText(QRect(area.left() + 10, y - metrics.height() - 2, area.width() - 20, metrics.height()),
                     Qt::AlignLeft,
                     legend_.title + (shown < static_cast<int>(legend_.swatches.size())
                                          ? QString(" (first %1 of %2)").arg(shown).arg(legend_.swatches.size())
                                          : QString()));
    for (int i = 0; i < shown; ++i) {
      const int cx = area.left() + 10 + (i % columns) * cell, cy = y + (i / columns) * (box + 5);
      const auto& [text, color] = legend_.swatches[static_cast<std::size_t>(i)];
      painter.fillRect(QRect(cx, cy, box, box), color);
      painter.drawRect(QRect(cx, cy, box, box));
      painter.drawText(QRect(cx + box + 3, cy - 3, cell - box - 3, box + 6), Qt::AlignLeft | Qt::AlignVCenter, text);
    }
  }
}

void MeshView::paintGL() {
  const auto start = std::chrono::steady_clock::now();
  const qreal ratio = devicePixelRatio();
  paintScene(static_cast<int>(width() * ratio), static_cast<int>(height() * ratio));
  if (!caption_.isEmpty() || !legend_.empty()) {
    QPainter painter(this);
    paintOverlayText(painter, rect());
  }
  drawMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

QImage MeshView::render(const QSize& size) {
  makeCurrent();
  if (!initialized_) {
    doneCurrent();
    return {};
  }
  QOpenGLFramebufferObjectFormat format;
  format.setAttachment(QOpenGLFramebufferObject::CombinedDepthStencil);
  format.setSamples(4);
  QOpenGLFramebufferObject target(size, format);
  target.bind();
  paintScene(size.width(), size.height());
  {
    QOpenGLPaintDevice device(size);
    QPainter painter(&device);
    paintOverlayText(painter, QRect(QPoint(0, 0), size));
  }
  QImage image = target.toImage();
  target.release();
  doneCurrent();
  return image.convertToFormat(QImage::Format_RGB32);
}

QVector3D MeshView::project(const Eigen::Vector3d& p) const {
  const QMatrix4x4 m = camera_->projection(width() / std::max(1.0, double(height()))) * camera_->view();
  const QVector3D ndc = m.map(QVector3D(float(p.x()), float(p.y()), float(p.z())));
  return {float((ndc.x() + 1) * 0.5 * width()), float((1 - ndc.y()) * 0.5 * height()), float((ndc.z() + 1) * 0.5)};
}

void MeshView::mousePressEvent(QMouseEvent* e) { lastMouse_ = pressMouse_ = e->position().toPoint(); }

void MeshView::mouseMoveEvent(QMouseEvent* e) {
  const QPoint p = e->position().toPoint();
  const bool panning = (e->buttons() & (Qt::RightButton | Qt::MiddleButton)) ||
                       ((e->buttons() & Qt::LeftButton) && (e->modifiers() & Qt::ShiftModifier));
  if (panning)
    camera_->pan(double(p.x() - lastMouse_.x()) / std::max(1, height()),
                 double(p.y() - lastMouse_.y()) / std::max(1, height()));
  else if (e->buttons() & Qt::LeftButton)
    camera_->rotate(0.4 * (p.x() - lastMouse_.x()), 0.4 * (p.y() - lastMouse_.y()));
  lastMouse_ = p;
}

void MeshView::mouseReleaseEvent(QMouseEvent* e) {
  // A click (no drag) picks.
  if (e->button() == Qt::LeftButton && (e->position().toPoint() - pressMouse_).manhattanLength() <= 3)
    emit clicked(e->position().toPoint(), e->modifiers());
}

void MeshView::wheelEvent(QWheelEvent* e) { camera_->zoom(std::pow(0.999, e->angleDelta().y())); }

}  // namespace skinning::gui
