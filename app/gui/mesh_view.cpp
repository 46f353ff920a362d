#include "mesh_view.h"

#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>
#include <cmath>

#include "skinning/mesh.h"

namespace skinning::gui {

void OrbitCamera::frame(const Eigen::Vector3d& center, double radius) {
  center_ = center;
  radius_ = std::max(radius, 1e-9);
  // The bounding sphere fits the 35-degree field of view with a margin.
  distance_ = radius_ / std::sin(17.5 * M_PI / 180.0);
  emit changed();
}

QMatrix4x4 OrbitCamera::view() const {
  QMatrix4x4 m;
  m.translate(0, 0, static_cast<float>(-distance_));
  m.rotate(static_cast<float>(pitch_), 1, 0, 0);
  m.rotate(static_cast<float>(yaw_), 0, 1, 0);
  m.translate(static_cast<float>(-center_.x()), static_cast<float>(-center_.y()), static_cast<float>(-center_.z()));
  return m;
}

QMatrix4x4 OrbitCamera::projection(double aspect) const {
  QMatrix4x4 m;
  // 35 degrees across the narrower side of the view.
  const double fovy = aspect >= 1.0 ? 35.0 : 2.0 * std::atan(std::tan(17.5 * M_PI / 180.0) / aspect) * 180.0 / M_PI;
  m.perspective(static_cast<float>(fovy), static_cast<float>(aspect), static_cast<float>(0.02 * radius_),
                static_cast<float>(distance_ + 10 * radius_));
  return m;
}

void OrbitCamera::rotate(double dx, double dy) {
  yaw_ += dx;
  pitch_ = std::clamp(pitch_ + dy, -89.0, 89.0);
  emit changed();
}

void OrbitCamera::zoom(double factor) {
  distance_ = std::clamp(distance_ * factor, 0.2 * radius_, 50 * radius_);
  emit changed();
}

void OrbitCamera::setAngles(double yaw, double pitch) {
  yaw_ = yaw;
  pitch_ = std::clamp(pitch, -89.0, 89.0);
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
out vec3 vertexColor;
void main() {
  viewNormal = mat3(modelView) * normal;
  vertexColor = color;
  gl_Position = projection * modelView * vec4(position, 1.0);
})";
const char* kFragmentShader = R"(#version 330 core
in vec3 viewNormal;
in vec3 vertexColor;
out vec4 fragment;
void main() {
  vec3 n = normalize(viewNormal);
  float diffuse = abs(n.z);            // headlight, two-sided
  fragment = vec4(vertexColor * (0.25 + 0.75 * diffuse), 1.0);
})";
}  // namespace

MeshView::MeshView(OrbitCamera* camera, QWidget* parent) : QOpenGLWidget(parent), camera_(camera) {
  setMinimumSize(320, 320);
  connect(camera_, &OrbitCamera::changed, this, qOverload<>(&QWidget::update));
}

MeshView::~MeshView() {
  if (!initialized_) return;
  makeCurrent();
  for (Buffers* b : {&mesh_, &skeleton_}) {
    b->vertices.destroy();
    b->indices.destroy();
    b->vao.destroy();
  }
  doneCurrent();
}

void MeshView::fill(Buffers& b, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd* C,
                    const Eigen::Vector3f& uniformColor) {
  // Faces that index past V would make the GPU read outside the buffer: draw nothing.
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= V.rows() || F.cols() != 3 || V.cols() != 3)) {
    b.data.clear();
    b.triangles.clear();
    b.dirty = true;
    return;
  }
  const Eigen::MatrixXd N = vertexNormals(V, F);  // the mesh deforms every frame
  b.data.resize(static_cast<std::size_t>(V.rows()) * 9);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    float* d = &b.data[static_cast<std::size_t>(i) * 9];
    for (int k = 0; k < 3; ++k) {
      d[k] = static_cast<float>(V(i, k));
      d[3 + k] = static_cast<float>(N(i, k));
      d[6 + k] = C && C->rows() == V.rows() ? static_cast<float>((*C)(i, k)) : uniformColor[k];
    }
  }
  b.triangles.resize(static_cast<std::size_t>(F.size()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) b.triangles[static_cast<std::size_t>(3 * f + k)] = static_cast<unsigned>(F(f, k));
  b.dirty = true;
}

void MeshView::setMesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& C) {
  fill(mesh_, V, F, &C, Eigen::Vector3f(0.8f, 0.8f, 0.8f));
  update();
}

void MeshView::setSkeleton(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  fill(skeleton_, V, F, nullptr, Eigen::Vector3f(0.95f, 0.55f, 0.1f));
  update();
}

void MeshView::setCaption(const QString& caption, const QColor& color) {
  caption_ = caption;
  captionColor_ = color;
  update();
}

void MeshView::initializeGL() {
  initializeOpenGLFunctions();
  program_.addShaderFromSourceCode(QOpenGLShader::Vertex, kVertexShader);
  program_.addShaderFromSourceCode(QOpenGLShader::Fragment, kFragmentShader);
  program_.link();
  for (Buffers* b : {&mesh_, &skeleton_}) {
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
  b.vertices.allocate(b.data.data(), static_cast<int>(b.data.size() * sizeof(float)));
  b.indices.bind();
  b.indices.allocate(b.triangles.data(), static_cast<int>(b.triangles.size() * sizeof(unsigned)));
  b.indexCount = static_cast<int>(b.triangles.size());
  b.dirty = false;
}

void MeshView::draw(Buffers& b) {
  b.vao.bind();
  upload(b);
  if (b.indexCount > 0) glDrawElements(GL_TRIANGLES, b.indexCount, GL_UNSIGNED_INT, nullptr);
  b.vao.release();
}

void MeshView::paintGL() {
  glClearColor(0.96f, 0.96f, 0.97f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  program_.bind();
  program_.setUniformValue("modelView", camera_->view());
  program_.setUniformValue("projection", camera_->projection(width() / std::max(1.0, double(height()))));
  glEnable(GL_DEPTH_TEST);
  draw(mesh_);
  // The skeleton is always visible: drawn over the mesh, with its own depth order.
  glClear(GL_DEPTH_BUFFER_BIT);
  draw(skeleton_);
  program_.release();
  if (!caption_.isEmpty()) {
    QPainter painter(this);
    painter.setPen(captionColor_);
    painter.setFont(QFont("Sans", 11));
    painter.drawText(rect().adjusted(10, 8, -10, -8), Qt::AlignTop | Qt::AlignLeft | Qt::TextWordWrap, caption_);
  }
}

void MeshView::mousePressEvent(QMouseEvent* e) { lastMouse_ = e->position().toPoint(); }

void MeshView::mouseMoveEvent(QMouseEvent* e) {
  const QPoint p = e->position().toPoint();
  if (e->buttons() & Qt::LeftButton) camera_->rotate(0.4 * (p.x() - lastMouse_.x()), 0.4 * (p.y() - lastMouse_.y()));
  lastMouse_ = p;
}

void MeshView::wheelEvent(QWheelEvent* e) { camera_->zoom(std::pow(0.999, e->angleDelta().y())); }

}  // namespace skinning::gui
