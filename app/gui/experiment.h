#pragma once
// The viewer's whole state as plain data, and its experiment file: a small JSON
// document that reproduces a picture (character, methods and parameters per
// view, color mode and range, pose, camera, display options).
//
//   skinning-viewer --experiment F.json --screenshot out.png
//
// Format (version 1; every key optional, defaults as in ViewerSettings):
//   {"version": 1, "character": "path", "animation": "all",
//    "views": [{"handles": {"name": "file", "parameters": ["k=v"]},
//               "solver": {...}, "deformer": {...}}, ...],           // 1 to 4 views
//    "color": {"mode": "difference", "bone": 3, "reference": "view 1" | "truth",
//              "fixed_range": false, "lo": 0, "hi": 1},
//    "overlay": false,
//    "pose": {"source": "animation" | "rest" | "example" | "stress", "example": 0,
//             "time": 0.5, "duration": 2, "pose_file": "pose.dmat",
//             "bones": [{"bone": 3, "twist": 90, "bend": 0, "side": 0}]},
//    "truth": "mesh.obj", "obj": "shown.obj",
//    "camera": {"center": [x, y, z], "distance": 3, "yaw": 0, "pitch": 10, "orthographic": false,
//               "zoom": 1},                   // zoom: without center/distance, closer than the framing
//    "display": {"skeleton": true, "mesh": true, "wireframe": false, "flat": false, "skeleton_on_top": true,
//                "skeleton_style": "auto" | "thin" | "full", "bone_labels": "auto" | "on" | "off"}}
// Relative paths are relative to the experiment file's folder.
#include <QString>
#include <QStringList>
#include <memory>
#include <optional>
#include <vector>

#include "mesh_view.h"
#include "skinning/bone_posing.h"
#include "skinning/keyed_clip.h"
#include "skinning/workbench.h"

namespace skinning::gui {

inline constexpr int kMaxViews = 4;

// ViewerSettings::skeletonStyle: "auto" draws the skeleton thin and translucent
// in comparisons (the difference mode, or more than one view) and full otherwise.
inline const QStringList kSkeletonStyles = {"auto", "thin", "full"};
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
  QString boneLabels = "auto";     // one of kBoneLabelChoices
  bool showMesh = true;
  RenderOptions render;
  std::optional<CameraState> camera;  // unset: framed to the character
  double yaw = 0, pitch = 10;         // used when camera is unset
  bool orthographic = false;
  double zoom = 1.0;   // > 1 moves the framed camera closer (distance / zoom)
  QString staticMesh;  // an OBJ (same vertex count) shown instead of the deformed mesh
  QString truthMesh;   // an OBJ (same vertex count): the ground truth of the difference mode
  // The character of `dataset`, if the host loaded it already (to check its
  // options against it); otherwise the window loads `dataset`.
  std::shared_ptr<Character> character;
};

// Throws Error naming the file and the key for unreadable files, bad JSON, or
// values of the wrong type or out of range.
ViewerSettings readExperiment(const QString& path);
// The JSON text (written by the caller, atomically).
std::string experimentJson(const ViewerSettings& settings);

}  // namespace skinning::gui
