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
constexpr int kBarWidth = 14, kSwatchBox = 11, kMargin = 10;

QFont overlayFont() {
  QFont font("Sans");
  font.setPixelSize(13);
  return font;
}

// A tick label: 3 significant digits, in plain notation where that stays short
// (0.00123, 12.3, 1230), scientific only for very small or large values.
QString tickText(double value, const QString& unit) {
  const double a = std::abs(value);
  QString text;
  if (a < 1e-12) {
    text = "0";
  } else if (a >= 1e-3 && a < 1e5) {
    const int decimals = std::max(0, 2 - static_cast<int>(std::floor(std::log10(a))));
    text = QString::number(value, 'f', decimals);
    if (text.contains('.')) {
      while (text.endsWith('0')) text.chop(1);
      if (text.endsWith('.')) text.chop(1);
    }
  } else {
    text = QString::number(value, 'g', 3);
  }
  return text + unit;
}

// The swatches fitted in `width`: how many per row, how many shown, rows.
struct SwatchGrid {
  int cell = 0, columns = 1, shown = 0, rows = 0;
};
SwatchGrid swatchGrid(const QFontMetrics& metrics, int width, int count) {
  SwatchGrid g;
  g.cell = kSwatchBox + 6 + metrics.horizontalAdvance("000");
  g.columns = std::max(1, (width - 2 * kMargin) / g.cell);
  g.shown = std::min(count, g.columns * 3);
  g.rows = (g.shown + g.columns - 1) / g.columns;
  return g;
}
// The camera's view matrix: orbit about state.center.
QMatrix4x4 viewMatrix(const CameraState& state) {
  QMatrix4x4 m;
  m.translate(0, 0, static_cast<float>(-state.distance));
  m.rotate(static_cast<float>(state.pitch), 1, 0, 0);
  m.rotate(static_cast<float>(state.yaw), 0, 1, 0);
  const Eigen::Vector3d& c = state.center;
  m.translate(static_cast<float>(-c.x()), static_cast<float>(-c.y()), static_cast<float>(-c.z()));
  return m;
}

// The camera's projection for a view of `aspect` (width / height); radius: the framed size.
QMatrix4x4 projectionMatrix(const CameraState& state, double radius, double aspect) {
  QMatrix4x4 m;
  const double tanHalf = std::tan(kHalfFieldOfView * M_PI / 180.0);
  const float nearPlane = static_cast<float>(std::max(0.02 * radius, state.distance - 10 * radius));
  const float farPlane = static_cast<float>(state.distance + 10 * radius);
  if (state.orthographic) {
    // The same visible extent at the target as the perspective view.
    const double halfHeight = state.distance * tanHalf / std::min(1.0, aspect);
    m.ortho(static_cast<float>(-halfHeight * aspect), static_cast<float>(halfHeight * aspect),
            static_cast<float>(-halfHeight), static_cast<float>(halfHeight), 0.02f * static_cast<float>(radius),
            farPlane);
    return m;
  }
  const double fovy = aspect >= 1.0 ? 2 * kHalfFieldOfView : 2.0 * std::atan(tanHalf / aspect) * 180.0 / M_PI;
  m.perspective(static_cast<float>(fovy), static_cast<float>(aspect), std::min(nearPlane, 0.02f * float(radius)),
                farPlane);
  return m;
}

}  // namespace

void OrbitCamera::frame(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  boxLo_ = lo;
  boxHi_ = hi;
  state_.center = 0.5 * (lo + hi);
  radius_ = std::max(0.5 * (hi - lo).norm(), 1e-9);
  // The bounding sphere fits the field of view (fitted() then fills the view with the box).
  state_.distance = framedDistance_ = radius_ / std::sin(kHalfFieldOfView * M_PI / 180.0);
  emit changed();
}

void OrbitCamera::refit(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d offset = state_.center - 0.5 * (boxLo_ + boxHi_);
  const double zoom = framedDistance_ > 0 ? state_.distance / framedDistance_ : 1.0;
  frame(lo, hi);
  state_.center += offset;
  state_.distance *= zoom;
  emit changed();
}

QMatrix4x4 OrbitCamera::fitTransform(double aspect) const {
  if (!(framedDistance_ > 0)) return {};
  // The framing camera: the box's center at the framing distance, the current angles.
  CameraState framing = state_;
  framing.center = 0.5 * (boxLo_ + boxHi_);
  framing.distance = framedDistance_;
  const QMatrix4x4 m = projectionMatrix(framing, radius_, aspect) * viewMatrix(framing);
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p((corner & 1 ? boxHi_ : boxLo_).x(), (corner & 2 ? boxHi_ : boxLo_).y(),
                            (corner & 4 ? boxHi_ : boxLo_).z());
    const QVector3D ndc = m.map(QVector3D(float(p.x()), float(p.y()), float(p.z())));
    x0 = std::min(x0, double(ndc.x())), x1 = std::max(x1, double(ndc.x()));
    y0 = std::min(y0, double(ndc.y())), y1 = std::max(y1, double(ndc.y()));
  }
  if (!(x1 > x0) || !(y1 > y0)) return {};
  // Scale about the box's projected center, in clip space (x' = s (x - c w)).
  const double scale = 2 * kFitFraction / std::max(x1 - x0, y1 - y0);
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  return QMatrix4x4(float(scale), 0, 0, float(-scale * cx), 0, float(scale), 0, float(-scale * cy), 0, 0, 1, 0, 0, 0, 0,
                    1);
}

QMatrix4x4 OrbitCamera::fittedProjection(double aspect) const { return fitTransform(aspect) * projection(aspect); }

QMatrix4x4 OrbitCamera::view() const { return viewMatrix(state_); }

QMatrix4x4 OrbitCamera::projection(double aspect) const { return projectionMatrix(state_, radius_, aspect); }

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
  // The visible height at the target, narrowed by the fit (so the mesh follows the mouse).
  const double height =
      2 * state_.distance * std::tan(kHalfFieldOfView * M_PI / 180.0) / std::max(1e-6, double(fitTransform(1.0)(1, 1)));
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
layout(location = 3) in vec2 uv;
uniform mat4 modelView;
uniform mat4 projection;
out vec3 viewNormal;
out vec3 viewPosition;
out vec3 vertexColor;
out vec2 textureCoordinates;
void main() {
  viewNormal = mat3(modelView) * normal;
  textureCoordinates = uv;
  vec4 p = modelView * vec4(position, 1.0);
  viewPosition = p.xyz;
  vertexColor = color;
  gl_Position = projection * p;
})";
const char* kFragmentShader = R"(#version 330 core
in vec3 viewNormal;
in vec3 viewPosition;
in vec3 vertexColor;
in vec2 textureCoordinates;
uniform int surface;          // 0 the vertex colors, 1 the texture, 2 the checkerboard (SurfaceStyle)
uniform sampler2D baseColor;
uniform float checkerScale;
uniform vec3 checkerLight;
uniform vec3 checkerDark;
uniform int flatShading;
uniform vec4 overrideColor;   // alpha > 0: this color (wireframe, overlay) instead of the vertex colors
uniform int unlit;
uniform float alphaScale;     // translucency of the whole draw (the thin skeleton)
out vec4 fragment;
void main() {
  vec3 n = flatShading == 1 ? normalize(cross(dFdx(viewPosition), dFdy(viewPosition))) : normalize(viewNormal);
  float diffuse = abs(n.z);            // headlight, two-sided
  vec3 base = vertexColor;
  if (surface == 1) {
    base = texture(baseColor, textureCoordinates).rgb;
  } else if (surface == 2) {
    vec2 square = floor(textureCoordinates * checkerScale);
    base = mod(square.x + square.y, 2.0) < 0.5 ? checkerLight : checkerDark;
  }
  if (overrideColor.a > 0.0) base = overrideColor.rgb;
  float alpha = (overrideColor.a > 0.0 ? overrideColor.a : 1.0) * alphaScale;
  fragment = vec4(unlit == 1 ? base : base * (0.25 + 0.75 * diffuse), alpha);
})";
}  // namespace

MeshView::MeshView(OrbitCamera* camera, QWidget* parent) : QOpenGLWidget(parent), camera_(camera) {
  setMinimumSize(200, 200);
  setMouseTracking(true);  // the gizmo's hover highlight
  connect(camera_, &OrbitCamera::changed, this, qOverload<>(&QWidget::update));
}

MeshView::~MeshView() {
  if (!initialized_) return;
  makeCurrent();
  surface_.texture.reset();
  surface_.coordinates.destroy();
  for (Buffers* b : {&mesh_, &skeleton_, &overlay_, &slicePlane_, &sliceOutline_}) {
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

void MeshView::setTextureCoordinates(const Eigen::MatrixXd& UV) {
  fillTextureCoordinates(UV, surface_.cpu);
  surface_.dirty = true;
  update();
}

void MeshView::setTexture(const QImage& image) {
  surface_.image = image;
  surface_.imageDirty = true;
  update();
}

void MeshView::uploadSurface() {
  // Attribute 3 only while there are as many coordinates as the mesh has vertices (the GPU never reads past them).
  const bool fits = !surface_.cpu.empty() && surface_.cpu.size() / 2 == mesh_.cpu.data.size() / 9;
  if (surface_.dirty || fits != surface_.present) {
    mesh_.vao.bind();
    surface_.coordinates.bind();
    if (fits) {
      surface_.coordinates.allocate(surface_.cpu.data(), static_cast<int>(surface_.cpu.size() * sizeof(float)));
      glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
      glEnableVertexAttribArray(3);
    } else {
      glDisableVertexAttribArray(3);
    }
    mesh_.vao.release();
    surface_.present = fits;
    surface_.dirty = false;
  }
  if (surface_.imageDirty) {
    surface_.texture.reset();
    if (!surface_.image.isNull()) {
      // Row 0 of the image at v = 0 (glTF's convention): uploaded as is, not mirrored.
      surface_.texture = std::make_unique<QOpenGLTexture>(surface_.image.convertToFormat(QImage::Format_RGBA8888),
                                                          QOpenGLTexture::GenerateMipMaps);
      surface_.texture->setMinificationFilter(QOpenGLTexture::LinearMipMapLinear);
      surface_.texture->setMagnificationFilter(QOpenGLTexture::Linear);
      surface_.texture->setWrapMode(QOpenGLTexture::Repeat);
    }
    surface_.imageDirty = false;
  }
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

void MeshView::setSlice(const Eigen::MatrixXd& planeV, const Eigen::MatrixXi& planeF, const Eigen::MatrixXd& outlineV,
                        const Eigen::MatrixXi& outlineF, const QColor& outlineColor) {
  fill(slicePlane_, planeV, planeF, nullptr, Eigen::Vector3f(0.55f, 0.7f, 0.9f));
  fill(sliceOutline_, outlineV, outlineF, nullptr,
       Eigen::Vector3f(float(outlineColor.redF()), float(outlineColor.greenF()), float(outlineColor.blueF())));
  outlineColor_ = outlineColor;
  update();
}

void MeshView::setInset(const SectionInset& inset) {
  inset_ = inset;
  update();
}

QRect MeshView::insetRect(const QSize& size) const {
  if (inset_.empty()) return {};
  const QRect scene = sceneRect(size);
  const QSize inset = insetSize(inset_, size);
  return QRect(QPoint(scene.left() + kMargin, std::max(scene.top(), scene.bottom() - kMargin - inset.height())), inset);
}

void MeshView::setLabels(std::vector<Label> labels) {
  labels_ = std::move(labels);
  update();
}

int MeshView::barColumnWidth(const QFontMetrics& metrics) const {
  if (legend_.colors.empty()) return 0;
  int labelWidth = 0;
  for (double v : {legend_.lo, 0.5 * (legend_.lo + legend_.hi), legend_.hi})
    labelWidth = std::max(labelWidth, metrics.horizontalAdvance(tickText(v * legend_.labelScale, legend_.unit)));
  // Room for the bar and its labels, and for the title wrapped above it.
  return std::max(kMargin + kBarWidth + 4 + labelWidth + 12, metrics.horizontalAdvance("bounding-box") + 16);
}

int MeshView::swatchRowsHeight(const QFontMetrics& metrics, int width) const {
  if (legend_.swatches.empty()) return 0;
  const SwatchGrid g = swatchGrid(metrics, width, static_cast<int>(legend_.swatches.size()));
  return 8 + g.rows * (kSwatchBox + 5) + metrics.height() + 2 + 6;
}

QRect MeshView::sceneRect(const QSize& size) const {
  const QFontMetrics metrics(overlayFont());
  const int right = barColumnWidth(metrics);
  const int bottom = swatchRowsHeight(metrics, size.width() - right);
  int top = 0;
  if (!caption_.isEmpty())
    top = 8 + metrics
                  .boundingRect(QRect(0, 0, std::max(1, size.width() - 2 * kMargin), 100000),
                                Qt::AlignTop | Qt::AlignLeft | Qt::TextWordWrap, caption_)
                  .height();
  // Never less than half the view for the scene.
  top = std::min(top, size.height() / 4);
  const int height = std::max(size.height() / 2, size.height() - top - bottom);
  return QRect(0, std::min(top, size.height() - height), std::max(size.width() / 2, size.width() - right), height);
}

void MeshView::initializeGL() {
  initializeOpenGLFunctions();
  program_.addShaderFromSourceCode(QOpenGLShader::Vertex, kVertexShader);
  program_.addShaderFromSourceCode(QOpenGLShader::Fragment, kFragmentShader);
  program_.link();
  for (Buffers* b : {&mesh_, &skeleton_, &overlay_, &slicePlane_, &sliceOutline_}) {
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
  surface_.coordinates.create();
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

void MeshView::paintScene(int width, int height, const QRect& scene) {
  glViewport(0, 0, width, height);
  glClearColor(0.96f, 0.96f, 0.97f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  // The scene only in its rectangle (GL counts rows from the bottom).
  glViewport(scene.x(), height - scene.y() - scene.height(), scene.width(), scene.height());
  program_.bind();
  program_.setUniformValue("modelView", camera_->view());
  program_.setUniformValue("projection",
                           camera_->fittedProjection(scene.width() / std::max(1.0, double(scene.height()))));
  program_.setUniformValue("alphaScale", 1.0f);
  program_.setUniformValue("flatShading", options_.flat ? 1 : 0);
  program_.setUniformValue("overrideColor", QVector4D(0, 0, 0, 0));
  program_.setUniformValue("unlit", 0);
  uploadSurface();
  const bool textured = options_.surface == SurfaceStyle::Texture && surface_.texture;
  const int surface = !surface_.present ? 0 : textured ? 1 : options_.surface == SurfaceStyle::Checker ? 2 : 0;
  program_.setUniformValue("surface", surface);
  program_.setUniformValue("checkerScale", options_.checkerScale);
  program_.setUniformValue("checkerLight", QVector3D(kCheckerLight[0], kCheckerLight[1], kCheckerLight[2]));
  program_.setUniformValue("checkerDark", QVector3D(kCheckerDark[0], kCheckerDark[1], kCheckerDark[2]));
  program_.setUniformValue("baseColor", 0);
  if (surface == 1) surface_.texture->bind(0);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  if (options_.wireframe) {
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 1.0f);
  }
  draw(mesh_);
  program_.setUniformValue("surface", 0);  // the wireframe, the overlay and the skeleton keep their colors
  if (surface == 1) surface_.texture->release(0);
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
  if (slicePlane_.indexCount > 0 || slicePlane_.dirty) {
    // The slice plane: translucent, tested against the mesh's depth but not writing it.
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    program_.setUniformValue("unlit", 1);
    program_.setUniformValue("overrideColor", QVector4D(0.55f, 0.7f, 0.9f, 0.35f));
    draw(slicePlane_);
    program_.setUniformValue("unlit", 0);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  program_.setUniformValue("overrideColor", QVector4D(0, 0, 0, 0));
  program_.setUniformValue("flatShading", 0);
  if (sliceOutline_.indexCount > 0 || sliceOutline_.dirty) {
    // The section outline over the mesh (it lies on the surface), flat in the view's color.
    glClear(GL_DEPTH_BUFFER_BIT);
    program_.setUniformValue("unlit", 1);
    draw(sliceOutline_);
    program_.setUniformValue("unlit", 0);
  }
  // On top: the skeleton is always visible, drawn over the mesh with its own depth order.
  if (options_.skeletonOnTop) glClear(GL_DEPTH_BUFFER_BIT);
  if (options_.skeletonAlpha < 1.0f) {
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    program_.setUniformValue("alphaScale", options_.skeletonAlpha);
  }
  draw(skeleton_);
  glDisable(GL_BLEND);
  program_.setUniformValue("alphaScale", 1.0f);
  program_.release();
}

void MeshView::paintOverlayText(QPainter& painter, const QRect& area, bool picture) {
  painter.setRenderHint(QPainter::Antialiasing);
  painter.setRenderHint(QPainter::TextAntialiasing);
  const QFont font = overlayFont();
  painter.setFont(font);
  const QFontMetrics metrics(font);
  const QRect scene = sceneRect(area.size()).translated(area.topLeft());
  paintLabels(painter, scene);
  if (!inset_.empty()) paintSectionInset(painter, insetRect(area.size()).translated(area.topLeft()), inset_);
  if (gizmo_.visible && (!picture || gizmo_.inPictures)) {
    const Projector project = [&](const Eigen::Vector3d& p) { return projectIn(scene, p); };
    const double radius = gizmoWorldRadius(gizmo_, project, screenRight());
    paintGizmo(painter, gizmo_, project, radius, picture ? -1 : highlightedRing());
  }
  if (!caption_.isEmpty()) {
    painter.setPen(captionColor_);
    painter.drawText(area.adjusted(kMargin, 8, -kMargin, -8), Qt::AlignTop | Qt::AlignLeft | Qt::TextWordWrap,
                     caption_);
  }
  if (!legend_.colors.empty()) {
    // A vertical bar in the right column (the scene is framed left of it): hi at
    // the top, lo at the bottom, the title with its unit wrapped above.
    const int column = barColumnWidth(metrics);
    // Centered, but below the caption with room for the title (as wrapped in the column).
    const int x = area.right() - column + kMargin;
    const int titleHeight = metrics
                                .boundingRect(QRect(0, 0, column - kMargin, 100000),
                                              Qt::AlignLeft | Qt::AlignTop | Qt::TextWordWrap, legend_.title)
                                .height();
    const int lowest = scene.top() + 8 + titleHeight + 8;
    const int barHeight = std::max(40, std::min(area.height() * 2 / 5, area.bottom() - 20 - lowest));
    const int y = std::max(area.top() + (area.height() - barHeight) / 2, lowest);
    const int n = static_cast<int>(legend_.colors.size());
    for (int i = 0; i < barHeight; ++i) {
      const int index = std::clamp((barHeight - 1 - i) * n / barHeight, 0, n - 1);
      painter.fillRect(QRect(x, y + i, kBarWidth, 1), legend_.colors[static_cast<std::size_t>(index)]);
    }
    painter.setPen(QColor(40, 40, 40));
    painter.drawRect(QRect(x, y, kBarWidth, barHeight));
    const int labelWidth = column - kMargin - kBarWidth - 4;
    auto label = [&](double value, int atY) {
      painter.drawText(QRect(x + kBarWidth + 4, atY - 9, labelWidth, 18), Qt::AlignLeft | Qt::AlignVCenter,
                       tickText(value * legend_.labelScale, legend_.unit));
    };
    label(legend_.hi, y);
    label(0.5 * (legend_.lo + legend_.hi), y + barHeight / 2);
    label(legend_.lo, y + barHeight);
    const QRect titleBox(x - 4, y - 8 - titleHeight, column - kMargin, titleHeight);
    painter.drawText(titleBox, Qt::AlignLeft | Qt::AlignBottom | Qt::TextWordWrap, legend_.title);
  }
  if (!legend_.swatches.empty()) {
    // Labeled swatches along the bottom edge (bone colors and numbers), below the scene.
    const int width = area.width() - barColumnWidth(metrics);
    const SwatchGrid g = swatchGrid(metrics, width, static_cast<int>(legend_.swatches.size()));
    int y = area.bottom() - 8 - g.rows * (kSwatchBox + 5);
    painter.setPen(QColor(40, 40, 40));
    painter.drawText(QRect(area.left() + kMargin, y - metrics.height() - 2, width - 2 * kMargin, metrics.height()),
                     Qt::AlignLeft,
                     legend_.title + (g.shown < static_cast<int>(legend_.swatches.size())
                                          ? QString(" (first %1 of %2)").arg(g.shown).arg(legend_.swatches.size())
                                          : QString()));
    for (int i = 0; i < g.shown; ++i) {
      const int cx = area.left() + kMargin + (i % g.columns) * g.cell, cy = y + (i / g.columns) * (kSwatchBox + 5);
      const auto& [text, color] = legend_.swatches[static_cast<std::size_t>(i)];
      painter.fillRect(QRect(cx, cy, kSwatchBox, kSwatchBox), color);
      painter.drawRect(QRect(cx, cy, kSwatchBox, kSwatchBox));
      painter.drawText(QRect(cx + kSwatchBox + 3, cy - 3, g.cell - kSwatchBox - 3, kSwatchBox + 6),
                       Qt::AlignLeft | Qt::AlignVCenter, text);
    }
  }
}

void MeshView::paintLabels(QPainter& painter, const QRect& scene) {
  if (labels_.empty()) return;
  const QMatrix4x4 m =
      camera_->fittedProjection(scene.width() / std::max(1.0, double(scene.height()))) * camera_->view();
  const QFontMetrics metrics(painter.font());
  for (const Label& label : labels_) {
    const QVector3D ndc =
        m.map(QVector3D(float(label.position.x()), float(label.position.y()), float(label.position.z())));
    if (std::abs(ndc.x()) > 1 || std::abs(ndc.y()) > 1 || std::abs(ndc.z()) > 1) continue;
    const QPointF at(scene.left() + (ndc.x() + 1) * 0.5 * scene.width(),
                     scene.top() + (1 - ndc.y()) * 0.5 * scene.height());
    // A box of the bone's color with a dark outline; the text black or white, whichever reads.
    const int w = metrics.horizontalAdvance(label.text) + 6, h = metrics.height();
    const QRectF box(at.x() - w / 2.0, at.y() - h / 2.0, w, h);
    painter.setPen(QPen(QColor(30, 30, 30), 1));
    painter.setBrush(label.color);
    painter.drawRoundedRect(box, 3, 3);
    painter.setPen(label.color.lightnessF() > 0.55 ? Qt::black : Qt::white);
    painter.drawText(box, Qt::AlignCenter, label.text);
  }
  painter.setBrush(Qt::NoBrush);
}

void MeshView::paintGL() {
  const auto start = std::chrono::steady_clock::now();
  const qreal ratio = devicePixelRatio();
  const QRect scene = sceneRect(size());
  paintScene(static_cast<int>(width() * ratio), static_cast<int>(height() * ratio),
             QRect(QPoint(int(scene.x() * ratio), int(scene.y() * ratio)),
                   QSize(int(scene.width() * ratio), int(scene.height() * ratio))));
  if (!caption_.isEmpty() || !legend_.empty() || !labels_.empty() || !inset_.empty() || gizmo_.visible) {
    QPainter painter(this);
    paintOverlayText(painter, rect(), picturing_);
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
  paintScene(size.width(), size.height(), sceneRect(size));
  {
    QOpenGLPaintDevice device(size);
    QPainter painter(&device);
    paintOverlayText(painter, QRect(QPoint(0, 0), size), true);
  }
  QImage image = target.toImage();
  target.release();
  doneCurrent();
  return image.convertToFormat(QImage::Format_RGB32);
}

QImage MeshView::grabPicture() {
  picturing_ = true;
  QImage image = grabFramebuffer();
  picturing_ = false;
  return image;
}

QVector3D MeshView::project(const Eigen::Vector3d& p) const { return projectIn(sceneRect(size()), p); }

QVector3D MeshView::projectIn(const QRect& scene, const Eigen::Vector3d& p) const {
  const QMatrix4x4 m =
      camera_->fittedProjection(scene.width() / std::max(1.0, double(scene.height()))) * camera_->view();
  const QVector3D ndc = m.map(QVector3D(float(p.x()), float(p.y()), float(p.z())));
  return {float(scene.left() + (ndc.x() + 1) * 0.5 * scene.width()),
          float(scene.top() + (1 - ndc.y()) * 0.5 * scene.height()), float((ndc.z() + 1) * 0.5)};
}

Eigen::Vector3d MeshView::screenRight() const {
  // The first row of the view's rotation: the world direction of the image's x axis.
  const QMatrix4x4 v = camera_->view();
  return Eigen::Vector3d(v(0, 0), v(0, 1), v(0, 2)).normalized();
}

// ---------------------------------------------------------------------------
// The rotation gizmo

void MeshView::setGizmo(const GizmoRings& gizmo) {
  gizmo_ = gizmo;
  if (!gizmo_.visible) hoveredRing_ = dragRing_ = -1;
  update();
}

double MeshView::gizmoRadius() const {
  return gizmoWorldRadius(
      gizmo_, [this](const Eigen::Vector3d& p) { return project(p); }, screenRight());
}

int MeshView::gizmoRingAt(const QPoint& position) const {
  return skinning::gui::gizmoRingAt(
      gizmo_, [this](const Eigen::Vector3d& p) { return project(p); }, gizmoRadius(), QPointF(position));
}

void MeshView::mousePressEvent(QMouseEvent* e) {
  lastMouse_ = pressMouse_ = e->position().toPoint();
  // A left press on a ring grabs it; anywhere else the drag orbits (or pans).
  dragRing_ = e->button() == Qt::LeftButton && !(e->modifiers() & Qt::ShiftModifier) ? gizmoRingAt(pressMouse_) : -1;
  if (dragRing_ >= 0) {
    dragSign_ = gizmoDragSign(
        gizmo_, [this](const Eigen::Vector3d& p) { return project(p); }, gizmoRadius(), dragRing_);
    update();
  }
}

void MeshView::mouseMoveEvent(QMouseEvent* e) {
  const QPoint p = e->position().toPoint();
  if (dragRing_ >= 0) {
    const QPointF center = project(gizmo_.center).toPointF();
    const double degrees = dragSign_ * sweptAngle(center, QPointF(lastMouse_), QPointF(p)) * 180.0 / M_PI;
    lastMouse_ = p;
    if (degrees != 0) emit gizmoDragged(dragRing_, degrees);
    return;
  }
  if (!e->buttons()) {
    const int ring = gizmo_.visible ? gizmoRingAt(p) : -1;
    if (ring != hoveredRing_) {
      hoveredRing_ = ring;
      update();
    }
  }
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
  if (dragRing_ >= 0 && e->button() == Qt::LeftButton) {
    dragRing_ = -1;  // a press on a ring is never a click that picks
    update();
    return;
  }
  // A click (no drag) picks.
  if (e->button() == Qt::LeftButton && (e->position().toPoint() - pressMouse_).manhattanLength() <= 3)
    emit clicked(e->position().toPoint(), e->modifiers());
}

void MeshView::wheelEvent(QWheelEvent* e) { camera_->zoom(std::pow(0.999, e->angleDelta().y())); }

}  // namespace skinning::gui
