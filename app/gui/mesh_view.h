#pragma once
// An OpenGL view of one deformed mesh with per-vertex colors and an optional
// skeleton overlay (drawn without depth test, so it is always visible).
//
// Inputs per frame: V (#V x 3), the fixed F (#F x 3) and C (#V x 3 colors in
// [0, 1]); the skeleton as a triangle mesh (core's skeletonMesh). Several views
// share one OrbitCamera so side-by-side comparisons stay aligned.
#include <QColor>
#include <QMatrix4x4>
#include <QOpenGLBuffer>
#include <QOpenGLFunctions_3_3_Core>
#include <QOpenGLShaderProgram>
#include <QOpenGLVertexArrayObject>
#include <QOpenGLWidget>
#include <QPoint>

#include <Eigen/Core>

namespace skinning::gui {

// Yaw/pitch/distance around a target; shared between views.
class OrbitCamera : public QObject {
  Q_OBJECT
 public:
  void frame(const Eigen::Vector3d& center, double radius);
  QMatrix4x4 view() const;
  QMatrix4x4 projection(double aspect) const;
  void rotate(double dxDegrees, double dyDegrees);
  void zoom(double factor);
  void setAngles(double yawDegrees, double pitchDegrees);

 signals:
  void changed();

 private:
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
  double radius_ = 1.0, distance_ = 3.0, yaw_ = 0.0, pitch_ = 10.0;
};

class MeshView : public QOpenGLWidget, protected QOpenGLFunctions_3_3_Core {
  Q_OBJECT
 public:
  MeshView(OrbitCamera* camera, QWidget* parent = nullptr);
  ~MeshView() override;

  // F changes only with the character; V and C per frame.
  void setMesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& C);
  void setSkeleton(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);  // empty hides it
  // Drawn over the top-left corner, wrapped to the view's width; errors in red.
  void setCaption(const QString& caption, const QColor& color = Qt::black);
  const QString& caption() const { return caption_; }

 protected:
  void initializeGL() override;
  void paintGL() override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;

 private:
  struct Buffers {
    QOpenGLVertexArrayObject vao;
    QOpenGLBuffer vertices{QOpenGLBuffer::VertexBuffer};
    QOpenGLBuffer indices{QOpenGLBuffer::IndexBuffer};
    int indexCount = 0;
    bool dirty = false;
    std::vector<float> data;  // interleaved position, normal, color
    std::vector<unsigned> triangles;
  };
  static void fill(Buffers& b, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd* C,
                   const Eigen::Vector3f& uniformColor);
  void upload(Buffers& b);
  void draw(Buffers& b);

  OrbitCamera* camera_;
  QOpenGLShaderProgram program_;
  Buffers mesh_, skeleton_;
  QString caption_;
  QColor captionColor_ = Qt::black;
  QPoint lastMouse_;
  bool initialized_ = false;
};

}  // namespace skinning::gui
