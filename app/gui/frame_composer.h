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
//   - resolves each view's reference (references.h) for the modes that
//     compare, and colors all views together (color_modes.h: shared ranges,
//     legends, readouts);
//   - writes the caption: the methods, the time, the readout, or the error;
// and once for the frame: the skeleton as a triangle mesh (the selected bone
// thicker and blue, grey links where a child's head leaves its parent's tail;
// thin and translucent in comparisons), posed and, for views that show the rest
// mesh, at rest; the bone numbers; the CPU timings; with the slice plane on,
// every view's cross-section by it, the section area as % of the rest section,
// the twist collapse of the selected bone, and the inset that overlays them.
#include <QColor>
#include <QString>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "color_modes.h"
#include "experiment.h"
#include "section_inset.h"
#include "skinning/session.h"

namespace skinning::gui {

// CPU time of the last frame, in milliseconds.
struct FrameTiming {
  double deform = 0;  // forward kinematics and every view's deformer
  double color = 0;   // color mode, legend and readouts
  double upload = 0;  // filling the views' vertex buffers
  double draw = 0;    // the views' last paint (upload to the GPU and draw calls)
  double slice = 0;   // the slice plane: every view's cross-section, outline and twist collapse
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
  QString reference;           // what the view is compared with (references.h); empty: the default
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
  // The default reference of views whose ComposerView::reference is empty; null: view 1.
  const Eigen::MatrixXd* reference = nullptr;
  QString referenceName;
  // What the per-view references "truth" and "sequence" name (references.h):
  // the ground truth (#V x 3) and the truth sequence's frames (each #V x 3; the
  // frame at `time` is sequenceFrameAt(time, duration, frames)); null: none loaded.
  const Eigen::MatrixXd* truth = nullptr;
  QString truthName;
  const std::vector<Eigen::MatrixXd>* truthSequence = nullptr;
  QString truthSequenceName;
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
  SliceSettings slice;  // the slice plane through the selected bone (slice_plane.h)
};

// Whether the skeleton is drawn thin and translucent: style "thin", or "auto"
// in a comparison (a mode that compares with a reference, or more than one view).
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
  // The slice plane's cut of the mesh the view shows (the deformed mesh by the
  // posed plane, or the rest mesh by the rest plane); empty when the slice is off.
  struct Section {
    std::vector<SectionLoop> loops;       // every loop and chain of the cut
    int measured = -1;                    // the loop around the bone (loopAround at the plane's origin), -1: none
    double area = std::nan("");           // the measured loop's area (mesh units squared)
    double percentOfRest = std::nan("");  // area / the rest section's area * 100
    double twistCollapse = std::nan("");  // core's twistCollapse of the selected bone for this view's mesh
    Mesh outline;                         // tubes along the loops, for drawing
  } section;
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
  // The slice plane (when FrameInput::slice.on): the plane at rest and posed, the
  // rest mesh's section (the 100% of every view), the square that draws the plane
  // (posed, and at rest for views that show the rest mesh) and the 2-D inset.
  struct Slice {
    bool on = false;
    PlaneFrame rest, posed;
    std::vector<SectionLoop> restLoops;
    int restMeasured = -1;
    double restArea = std::nan("");
    Mesh square, restSquare;
    SectionInset inset;
  } slice;
};

// The caption line of a view's section: "section 71.3% of rest, twist collapse 0.40".
QString sectionReadout(const ComposedView::Section& section);

// Composes frames of one character; reset() when the character changes (it
// keeps what is computed once per mesh: closedness, rest edge lengths).
class FrameComposer {
 public:
  ComposedFrame compose(const FrameInput& input);
  void reset();

 private:
  // The slice plane's part of compose() (frame_composer_slice.cpp): fills
  // out.slice and every view's section; before the captions, which show it.
  void composeSlice(const FrameInput& input, const SkeletonPose& pose, ComposedFrame& out);
  // The reference of view i (ComposerView::reference) into `frame`; the own
  // skinning is computed once per frame (skinDone).
  void resolveReference(const FrameInput& in, int i, ViewFrame& frame, bool& skinDone);
  std::optional<bool> closedSurface_;
  std::unique_ptr<EdgeDistortionMeter> edgeMeter_;
  std::unique_ptr<SelfIntersectionMeter> crossingMeter_;  // rest crossings, once per mesh
  Eigen::MatrixXd ownSkin_;                               // the "skin" reference of the frame
  // The rest section of the slice plane, kept while the bone and the slice settings stay.
  struct RestSection {
    int bone = -1;
    double at = 0, tiltA = 0, tiltB = 0;
    std::vector<SectionLoop> loops;
  };
  std::optional<RestSection> restSection_;
};

}  // namespace skinning::gui
