#pragma once
// An OpenGL view of one deformed mesh with per-vertex colors, an optional
// skeleton overlay, an optional translucent second mesh (overlay comparison),
// a caption and a color legend drawn into the picture (so every screenshot has
// them).
//
// Inputs per frame: V (#V x 3), the fixed F (#F x 3) and C (#V x 3 colors in
// [0, 1]); the skeleton as a triangle mesh (core's skeletonMesh). Several views
// share one OrbitCamera so side-by-side comparisons stay aligned.
//
// Mouse: left drag orbits, right or middle drag (or shift + left) pans, wheel
// zooms; a click without drag emits clicked() with the pixel and modifiers
// (the window picks bones and vertices with project()). With the rotation gizmo
// shown (rotation_gizmo.h), a left drag that starts on a ring turns the bone
// (gizmoDragged) instead of orbiting, and the ring under the mouse is highlighted.
#include <QColor>
#include <QMatrix4x4>
#include <QOpenGLBuffer>
#include <QOpenGLFunctions_3_3_Core>
#include <QOpenGLShaderProgram>
#include <QOpenGLTexture>
#include <QOpenGLVertexArrayObject>
#include <QOpenGLWidget>
#include <QPoint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "rotation_gizmo.h"
#include "section_inset.h"
#include "vertex_buffer.h"

namespace skinning::gui {

// Everything that places the camera; saved in experiment files.
struct CameraState {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double distance = 3.0, yaw = 0.0, pitch = 10.0;
  bool orthographic = false;
};

// Yaw/pitch/distance around a target; shared between views.
class OrbitCamera : public QObject {
  Q_OBJECT
 public:
  // Looks at the box [lo, hi] from a distance that fits its bounding sphere in
  // view; fitted() then scales the picture so the box's projection fills the view.
  void frame(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
  // Frames the box [lo, hi] instead of the framed one, keeping the angles and
  // what the user changed on top of the framing (zoom factor, pan offset).
  void refit(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
  QMatrix4x4 view() const;
  QMatrix4x4 projection(double aspect) const;
  // projection(aspect), then scaled and shifted in the image plane so the framed
  // box's projection (seen from the framing distance at the current angles)
  // fills kFitFraction of the view's width or height, centered; zoom, pan and
  // distance act on top of that. Without a framed box: projection(aspect).
  QMatrix4x4 fittedProjection(double aspect) const;
  static constexpr double kFitFraction = 0.88;
  void rotate(double dxDegrees, double dyDegrees);
  void zoom(double factor);
  // Moves the target by a fraction of the visible height (dx right, dy up).
  void pan(double dxFraction, double dyFraction);
  void setAngles(double yawDegrees, double pitchDegrees);
  void setOrthographic(bool on);
  CameraState state() const { return state_; }
  void setState(const CameraState& state);
  double radius() const { return radius_; }

 signals:
  void changed();

 private:
  // The image-plane scale and shift of fittedProjection (identity without a framed box).
  QMatrix4x4 fitTransform(double aspect) const;
  CameraState state_;
  double radius_ = 1.0;
  double framedDistance_ = 0;  // 0: no box framed
  Eigen::Vector3d boxLo_ = Eigen::Vector3d::Zero(), boxHi_ = Eigen::Vector3d::Zero();
};

// A color legend: a continuous bar (colors sampled from `colors` over [lo, hi])
// or a list of labeled swatches (bone colors).
struct Legend {
  QString title;  // with the unit, e.g. "distance to view 1 (% of the bounding-box diagonal)"
  double lo = 0, hi = 1;
  // The tick labels show value * labelScale followed by unit (e.g. 100 / diagonal and "%").
  double labelScale = 1;
  QString unit;
  std::vector<QColor> colors;                        // the bar from lo (first) to hi (last); empty: no bar
  std::vector<std::pair<QString, QColor>> swatches;  // labeled entries (at most ~24 are drawn)
  bool empty() const { return colors.empty() && swatches.empty(); }
};

// What colors the mesh's surface: its per-vertex colors, or per pixel from its texture coordinates
// (MeshView::setTextureCoordinates) the texture (MeshView::setTexture) or a checkerboard.
enum class SurfaceStyle { VertexColors, Texture, Checker };

struct RenderOptions {
  bool wireframe = false;      // triangle edges over the surface
  bool flat = false;           // per-face normals instead of smooth vertex normals
  bool skeletonOnTop = true;   // skeleton drawn over the mesh (else with depth)
  float skeletonAlpha = 1.0f;  // < 1: the skeleton translucent (the thin style of comparisons)
  SurfaceStyle surface = SurfaceStyle::VertexColors;
  float checkerScale = 16;  // Checker: squares per UV unit (u and v)
};

// The two colors of the checkerboard (before lighting): the square (floor(u s) + floor(v s)) even is light.
inline constexpr float kCheckerLight[3] = {0.95f, 0.95f, 0.93f}, kCheckerDark[3] = {0.2f, 0.24f, 0.34f};

// A text tag at a world point (bone numbers), drawn in a box of its color.
struct Label {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  QString text;
  QColor color;
};

class MeshView : public QOpenGLWidget, protected QOpenGLFunctions_3_3_Core {
  Q_OBJECT
 public:
  MeshView(OrbitCamera* camera, QWidget* parent = nullptr);
  ~MeshView() override;

  // F changes only with the character; V and C per frame.
  void setMesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& C);
  // Empty V hides it; C (#V x 3, optional) colors it (e.g. the selected bone).
  void setSkeleton(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& C = {});
  // Texture coordinates of the mesh's vertices, #V x 2 (v = 0 at the image's top row), for the Texture and
  // Checker surfaces; uploaded once (they change with the character only). Empty: none (those surfaces then draw
  // every pixel at (0, 0)).
  void setTextureCoordinates(const Eigen::MatrixXd& UV);
  // The base-colour texture (repeated, mipmapped); a null image removes it.
  void setTexture(const QImage& image);
  // A second mesh drawn translucent over the first (empty V hides it).
  void setOverlay(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const QColor& color);
  // Drawn over the top-left corner, wrapped to the view's width; errors in red.
  void setCaption(const QString& caption, const QColor& color = Qt::black);
  const QString& caption() const { return caption_; }
  void setLegend(const Legend& legend);
  const Legend& legend() const { return legend_; }
  void setRenderOptions(const RenderOptions& options);
  // The slice plane (slice_plane.h): its square (planeV/F, translucent) and the
  // section outline (tubes outlineV/F, drawn over the mesh in outlineColor);
  // empty V hides each.
  void setSlice(const Eigen::MatrixXd& planeV, const Eigen::MatrixXi& planeF, const Eigen::MatrixXd& outlineV,
                const Eigen::MatrixXi& outlineF, const QColor& outlineColor);
  // The 2-D section inset, drawn into the bottom-left corner of the scene
  // (above the swatches); empty: none.
  void setInset(const SectionInset& inset);
  const SectionInset& inset() const { return inset_; }
  // Where the inset is drawn in a view of `size` pixels (empty without an inset).
  QRect insetRect(const QSize& size) const;
  void setLabels(std::vector<Label> labels);
  const std::vector<Label>& labels() const { return labels_; }
  // The part of a view of `size` pixels the 3D scene is framed in: left of the
  // color bar, above the swatches, below the caption.
  QRect sceneRect(const QSize& size) const;

  // The view at exactly `size` pixels (offscreen), caption and legend included.
  QImage render(const QSize& size);
  // The view at its widget size as a picture (grabFramebuffer; the gizmo only
  // when it is shown in pictures).
  QImage grabPicture();
  // Pixel position (widget coordinates) and depth in [0, 1] of a world point.
  QVector3D project(const Eigen::Vector3d& p) const;
  // The rotation gizmo (hidden by default); its rings' world radius at this
  // widget's size; the ring under widget pixel `position` (-1: none); the ring
  // highlighted (hovered or dragged, -1: none).
  void setGizmo(const GizmoRings& gizmo);
  const GizmoRings& gizmo() const { return gizmo_; }
  double gizmoRadius() const;
  int gizmoRingAt(const QPoint& position) const;
  int highlightedRing() const { return dragRing_ >= 0 ? dragRing_ : hoveredRing_; }
  // Milliseconds the last paint took on the CPU side (buffer upload and draw calls).
  double drawMilliseconds() const { return drawMs_; }

 signals:
  void clicked(QPoint position, Qt::KeyboardModifiers modifiers);
  // A drag on ring `ring` turned by `degrees` about its axis (right-handed) since the last signal.
  void gizmoDragged(int ring, double degrees);

 protected:
  void initializeGL() override;
  void paintGL() override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;

 private:
  struct Buffers {
    QOpenGLVertexArrayObject vao;
    QOpenGLBuffer vertices{QOpenGLBuffer::VertexBuffer};
    QOpenGLBuffer indices{QOpenGLBuffer::IndexBuffer};
    int indexCount = 0;
    bool dirty = false;
    VertexBuffer cpu;  // filled per frame, uploaded at the next paint
  };
  // The mesh's texture coordinates (attribute 3) and texture, uploaded when changed.
  struct SurfaceData {
    QOpenGLBuffer coordinates{QOpenGLBuffer::VertexBuffer};
    std::vector<float> cpu;  // #V x 2
    bool dirty = false, present = false;
    std::unique_ptr<QOpenGLTexture> texture;
    QImage image;
    bool imageDirty = false;
  };
  void uploadSurface();
  static void fill(Buffers& b, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd* C,
                   const Eigen::Vector3f& uniformColor);
  void upload(Buffers& b);
  void draw(Buffers& b);
  // Clears the whole width x height target and draws the scene into `scene`
  // (top-left origin, in the target's pixels).
  void paintScene(int width, int height, const QRect& scene);
  // picture: render() (the gizmo only when it is shown in pictures).
  void paintOverlayText(QPainter& painter, const QRect& area, bool picture);
  // project() for a scene rectangle of any picture; the camera's right axis in the world.
  QVector3D projectIn(const QRect& scene, const Eigen::Vector3d& p) const;
  Eigen::Vector3d screenRight() const;
  void paintLabels(QPainter& painter, const QRect& scene);
  // Widths the legend takes: the right column of the bar, the bottom rows of swatches.
  int barColumnWidth(const QFontMetrics& metrics) const;
  int swatchRowsHeight(const QFontMetrics& metrics, int width) const;

  OrbitCamera* camera_;
  QOpenGLShaderProgram program_;
  Buffers mesh_, skeleton_, overlay_, slicePlane_, sliceOutline_;
  QColor outlineColor_;
  SectionInset inset_;
  SurfaceData surface_;
  QColor overlayColor_;
  QString caption_;
  QColor captionColor_ = Qt::black;
  Legend legend_;
  std::vector<Label> labels_;
  RenderOptions options_;
  QPoint lastMouse_, pressMouse_;
  GizmoRings gizmo_;
  int hoveredRing_ = -1, dragRing_ = -1;
  double dragSign_ = 1;
  bool initialized_ = false;
  bool picturing_ = false;  // grabPicture() is painting
  double drawMs_ = 0;
};

}  // namespace skinning::gui
