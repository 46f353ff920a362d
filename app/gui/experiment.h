#pragma once
// The viewer's whole state as plain data, and its experiment file: the format
// shared with `skinning evaluate --config` (core's skinning/experiment_file.h,
// documented in docs/experiments.md), which reproduces a picture (character,
// methods and parameters per view, color mode and range, pose, camera, display).
//
//   skinning-viewer --experiment F.json [--methods 1,3] --screenshot out.png
//
// Here the file's first character is shown and its methods are the views (at
// most kMaxViews; pick some of a larger grid with --methods). Relative paths
// are relative to the experiment file's folder.
#include <QString>
#include <QStringList>
#include <memory>
#include <optional>
#include <vector>

#include "mesh_view.h"
#include "skinning/bone_posing.h"
#include "skinning/experiment_file.h"
#include "skinning/keyed_clip.h"
#include "skinning/workbench.h"
#include "slice_plane.h"

namespace skinning::gui {

inline constexpr int kMaxViews = 4;
// ViewerSettings::metricsSamples: at most this many samples of the timeline.
inline constexpr int kMaxMetricsSamples = 10000;

// ViewerSettings::skeletonStyle: "auto" draws the skeleton thin and translucent
// in comparisons (the difference mode, or more than one view) and full otherwise.
// "translucent": the full radius, translucent.
inline const QStringList kSkeletonStyles = {"auto", "thin", "full", "translucent"};
// ViewerSettings::viewSkeletonStyles: a view's own style; "default" follows skeletonStyle, "none" hides it there.
inline const QStringList kViewSkeletonStyles = {"default", "full", "thin", "translucent", "none"};
// ViewerSettings::boneLabels: "auto" numbers the bones in the handles and bones modes.
inline const QStringList kBoneLabelChoices = {"auto", "on", "off"};

// The methods of one view: handles -> weights -> deformer. Empty names are the
// workbench's defaults (workbench.h), resolved for the character on screen.
using ViewSpec = MethodSet;

struct ViewerSettings {
  QString dataset;        // a course folder or a file a character reader takes (glTF, ...)
  std::string animation;  // clip of an imported file (chooseAnimation): "", "all", "together", an index or a name
  std::vector<ViewSpec> views{ViewSpec{}};  // 1 .. kMaxViews
  QString colorMode = "shading";            // see color_modes.h
  int bone = 0;                             // the selected bone
  QString reference = "view 1";             // difference mode: "view 1" or "truth"
  bool fixedRange = false;
  double rangeLo = 0, rangeHi = 1;
  bool overlay = false;              // view 2 drawn translucent over view 1
  QString poseSource = "animation";  // animation | rest | example | stress
  int example = 0;
  double duration = 0;  // 0: Animation::defaultDuration()
  double time = 0;
  QString poseFile;                         // a .dmat of reference frames played instead of the character's animation
  std::vector<BoneRotation> boneRotations;  // per bone (K, or empty), applied on top of the pose
  std::vector<PoseKey> keys;                // the keyed clip (keyed_clip.h): pose source "clip" plays it
  QString gizmo = "auto";                   // rotation gizmo: one of kGizmoChoices
  bool showSkeleton = true;
  QString skeletonStyle = "auto";  // one of kSkeletonStyles
  // Per view (index as views; missing entries "default"): one of kViewSkeletonStyles
  // (experiment files: "display.view_skeletons").
  std::vector<QString> viewSkeletonStyles;
  // The checker color mode's squares per UV unit, 1 to 1024 ("color.checker_scale").
  int checkerScale = 16;
  QString boneLabels = "auto";  // one of kBoneLabelChoices
  bool showMesh = true;
  RenderOptions render;
  std::optional<CameraState> camera;  // unset: framed to the character
  double yaw = 0, pitch = 10;         // used when camera is unset
  bool orthographic = false;
  double zoom = 1.0;      // > 1 moves the framed camera closer (distance / zoom)
  QString staticMesh;     // an OBJ (same vertex count) shown instead of the deformed mesh
  QString truthMesh;      // an OBJ (same vertex count): the ground truth of the difference mode
  QString truthSequence;  // a folder of OBJ frames: the "sequence" reference (references.h)
  // Per view (parallel to `views`, may be shorter): what the view is compared with
  // (references.h: "", "rest", "view 2", "example 0", "truth", "sequence", "skin"); the file's "color.references".
  std::vector<QString> viewReferences;
  SliceSettings slice;  // the slice plane through the selected bone
  // The metrics panel ("metrics" in the experiment file): the metrics plotted
  // over time (keys of timelineMetrics(), metrics_timeline.h) and the number of
  // samples (0: every reference frame of the animation or pose file, 60 for
  // clips and the stress test).
  QStringList metrics;
  int metricsSamples = 0;
  // The character of `dataset`, if the host loaded it already (to check its
  // options against it); otherwise the window loads `dataset`.
  std::shared_ptr<Character> character;
};

// The settings of an experiment file. `methods` picks the file's methods shown
// as views (1-based, at most kMaxViews; empty: all of them). Throws Error
// naming the file (and the line and key) for unreadable files, bad JSON,
// unknown keys, values of the wrong type or out of range, more than kMaxViews
// methods (with their count) when none are picked, and a pick outside the list.
ViewerSettings readExperiment(const QString& path, const std::vector<int>& methods = {});
// The experiment file of the settings (as ExperimentFile) and its JSON text
// (written by the caller, atomically).
ExperimentFile experimentOf(const ViewerSettings& settings);
std::string experimentJson(const ViewerSettings& settings);
// The settings of an experiment file (the conversion of readExperiment);
// `name` is used in messages.
ViewerSettings settingsOf(const ExperimentFile& experiment, const std::string& name,
                          const std::vector<int>& methods = {});

}  // namespace skinning::gui
