#pragma once
// One frame of the viewer's views, computed without widgets: the window reads
// its controls into a FrameInput, calls FrameComposer::compose, and hands the
// ComposedFrame to its MeshViews. Plain data in, plain data out, so the
// per-frame logic is tested without a display (test_frame_composer.cpp).
//
// Per view, compose():
//   - deforms the mesh with the view's bound session at the frame's pose
//     (Session::deform: forward kinematics once for all views); a deformer
//     that fails is reported in newFrameError once, and a view with an earlier
//     frameError is not deformed again (it shows the rest mesh);
//   - colors all views together (color_modes.h: shared ranges, legends,
//     readouts);
//   - writes the caption: the methods, the time, the readout, or the error;
// and once for the frame: the skeleton as a triangle mesh (the selected bone
// thicker and blue, grey links where a child's head leaves its parent's tail;
// thin and translucent in comparisons), posed and, for views that show the rest
// mesh, at rest; the bone numbers; the CPU timings.
#include <QColor>
#include <QString>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "color_modes.h"
#include "experiment.h"
#include "skinning/session.h"

namespace skinning::gui {

// CPU time of the last frame, in milliseconds.
struct FrameTiming {
  double deform = 0;  // forward kinematics and every view's deformer
  double color = 0;   // color mode, legend and readouts
  double upload = 0;  // filling the views' vertex buffers
  double draw = 0;    // the views' last paint (upload to the GPU and draw calls)
};

// (milliseconds are measured with core's millisecondsSince, session.h)

// The last component of a file or folder path ("/tmp/x/hand/" -> "hand"), so
// captions and the window never show the machine's paths.
QString displayName(const QString& path);
// `text` (an error message, a log line) with every absolute path in it ("/a/b/c.dmat",
// "~/x/y") shortened to its last component ("c.dmat", "y").
QString withoutPaths(const QString& text);

// The plugin name and the parameters that differ from its declared defaults,
// e.g. "lbs" or "harmonic (order=2)"; file parameters by their file name only
// ("file (path=weights.dmat)"). kind: "handles", "solver" or "deformer".
QString methodLabel(const Registry& registry, const std::string& kind, const MethodChoice& choice);

// What one view of the frame is made from.
struct ComposerView {
  Session* session = nullptr;  // the view's bound session; null: none yet (the rest mesh is shown)
  ViewSpec spec;               // the methods chosen for the view, named in its caption
  QString frameError;          // a failure on an earlier frame: the view is not deformed again
};

// The state of the window for one frame.
struct FrameInput {
  const Character* character = nullptr;
  const Registry* registry = nullptr;  // for the method labels of the captions
  std::vector<ComposerView> views;     // the views on screen, 1 .. kMaxViews
  bool ready = false;                  // the methods are set up
  bool busy = false;                   // a set-up is running: captions say "[updating ...]"
  QString setupError;                  // when not ready: why the last set-up failed (empty: none)
  PoseParameters pose;                 // the pose shown (K bones)
  double time = 0, duration = 1;       // seconds, for the captions
  bool atRest = false;                 // the pose source is the rest pose: set-up captions leave the time out
  ColorMode mode = ColorMode::Shading;
  int bone = 0;  // the selected bone (blue; the handle and weights modes)
  ColorRange range;
  const Eigen::MatrixXd* reference = nullptr;  // difference mode: the ground truth; null: view 1
  QString referenceName;
  const Eigen::MatrixXd* staticMesh = nullptr;  // --obj: shown instead of the deformed mesh, no skeleton
  QString staticMeshName;
  bool showSkeleton = true, showMesh = true;
  QString skeletonStyle = "auto";  // kSkeletonStyles: see thinSkeleton
  // Per view (index as views; missing or "default": skeletonStyle): kViewSkeletonStyles. A view whose style
  // draws differently from skeletonStyle gets its own drawing (ComposedView::ownSkeleton); "none" hides it there.
  std::vector<QString> viewSkeletonStyles;
  QString boneLabels = "auto";  // kBoneLabelChoices: see showsBoneLabels
  bool overlay = false;         // view 2 over view 1 (applies with at least two views)
  // The volume readouts test for self-intersections (still frames: screenshots,
  // GIF frames, paused playback; not while playing).
  bool checkSelfIntersections = false;
};

// Whether the skeleton is drawn thin and translucent: style "thin", or "auto"
// in a comparison (the difference mode, or more than one view).
bool thinSkeleton(const QString& style, ColorMode mode, int views);
// How a skeleton style draws (kSkeletonStyles or "none"): shown, thin (bones at a third of the radius), alpha
// (translucent: 0.35). "translucent" is the full radius at alpha 0.35; "thin" (and "auto" in a comparison) thin
// at alpha 0.35; "full" opaque.
struct SkeletonLook {
  bool shown = true, thin = false;
  float alpha = 1.0f;
  bool operator==(const SkeletonLook& o) const { return shown == o.shown && thin == o.thin && alpha == o.alpha; }
};
SkeletonLook skeletonLook(const QString& style, ColorMode mode, int views);
// Whether the bones are numbered: "on", or "auto" in the handles and bones modes.
bool showsBoneLabels(const QString& choice, ColorMode mode);

struct ComposedView {
  Eigen::MatrixXd V;      // #V x 3 deformed positions; empty where the view has none (rest mesh shown)
  bool deformed = false;  // V holds the view's result
  ViewColoring coloring;  // colors (#V x 3), legend, readout
  QString caption;
  QColor captionColor = Qt::black;  // red for errors
  QString newFrameError;            // the deformer failed on this frame (the first time)
  double deformMilliseconds = 0;
  bool shown = false;  // drawn in a view of its own (not hidden by the overlay)
  // A per-view skeleton style that draws differently from the frame's: this view's drawing (empty: hidden).
  bool ownSkeleton = false;
  Mesh skeleton;
  Eigen::MatrixXd skeletonColors;
  float skeletonAlpha = 1.0f;
};

struct ComposedFrame {
  std::vector<ComposedView> views;  // one per FrameInput::views
  bool overlay = false;             // view 2 is drawn over view 1
  // The skeleton drawing (empty when hidden), posed and at rest (the latter only
  // when a shown view has no result); colors #V x 3 of each mesh.
  Mesh skeleton, restSkeleton;
  Eigen::MatrixXd skeletonColors, restSkeletonColors;
  float skeletonAlpha = 1.0f;  // < 1: the thin, translucent style
  // Bone numbers at the middles of the bones, posed and at rest (empty when off).
  std::vector<Label> boneLabels, restBoneLabels;
  FrameTiming timing;  // deform and color
};

// Composes frames of one character; reset() when the character changes (it
// keeps what is computed once per mesh: closedness, rest edge lengths).
class FrameComposer {
 public:
  ComposedFrame compose(const FrameInput& input);
  void reset();

 private:
  std::optional<bool> closedSurface_;
  std::unique_ptr<EdgeDistortionMeter> edgeMeter_;
  std::unique_ptr<SelfIntersectionMeter> crossingMeter_;  // rest crossings, once per mesh
};

}  // namespace skinning::gui
