#pragma once
// The experiment file: one JSON format shared by the viewer (what it saves and
// opens with --experiment) and `skinning evaluate --config` (what it reads and
// saves beside its report as experiment.json). The schema, every key with its
// type, default and host, is documented in docs/experiments.md.
//
// This file only reads and writes the format: ExperimentFile is plain data,
// every key optional (an unset std::optional or an empty list means "not in
// the file": the host's own default applies). Each host converts the struct to
// its own settings (app/gui/experiment.cpp: ViewerSettings;
// app/evaluate/plan_file.cpp: evaluation::Plan) and parses no JSON itself.
//
//   ExperimentFile e = readExperimentFile("grid.json");   // throws Error "file:line: ..."
//   e.methods.push_back({{"cylinder", {}}, {"bbw", {}}, {"dqs", {}}});
//   writeFileAtomically("grid.json", experimentFileJson(e));
//
// Methods: "methods" (version 1: "views") is a list of {"handles", "solver",
// "deformer"}, each a method {"name", "parameters"} or just its name; an entry
// without one of them takes the first entry's, which takes the top-level
// "handles" / "solver". The shorthand "deformers": [...] (the evaluation's
// original keys) gives one method per deformer with the top-level handles and
// solver. In the viewer each method is a view, in the evaluation a column of
// the grid (cells = characters x methods).
//
// Adding a key: add the member to its group struct below and one line to that
// group's visitFields (experiment_file.cpp); the reader (type and range check,
// unknown-key list, line numbers) and the writer follow from that line. Then
// convert it in the host and list it in docs/experiments.md.
//
// Unknown keys are errors at every level, naming the file, the line and the key
// path ("grid.json:7: \"color.mod\": unknown key (mode, bone, ...)").
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "skinning/bone_posing.h"
#include "skinning/workbench.h"

namespace skinning {

inline constexpr int kExperimentFileVersion = 2;  // written; 1 (the viewer's first format) is read too

// "color": the viewer's color mode and range.
struct ExperimentColor {
  std::optional<std::string> mode;       // a color mode name (app/gui/color_modes.h)
  std::optional<int> bone;               // the selected bone
  std::optional<std::string> reference;  // the default reference of the comparing modes: "view 1" or "truth"
  std::optional<bool> fixedRange;        // "fixed_range"
  std::optional<double> lo, hi;          // the fixed range
  // "references": per method (view), in order, what it is compared with
  // (app/gui/references.h: "" the default, "rest", "view 2", "example 0",
  // "truth", "sequence", "skin"; checked by the viewer).
  std::optional<std::vector<std::string>> references;
  std::optional<int> checkerScale;  // "checker_scale": the checker mode's squares per UV unit, 1 .. 1024
};

// One entry of "pose.bones": a bone's rotation on top of the pose, degrees.
struct ExperimentBoneRotation {
  int bone = 0;
  BoneRotation rotation;
};

// "pose": what the viewer plays or holds.
struct ExperimentPose {
  std::optional<std::string> source;  // "animation", "rest", "example", "stress" or "clip"
  std::optional<int> example;
  std::optional<double> time, duration;  // seconds
  std::optional<std::string> poseFile;   // "pose_file": a .dmat of reference frames (resolved to the file's folder)
  std::optional<std::vector<ExperimentBoneRotation>> bones;
};

// "camera". Without center (and distance) the camera is framed to the
// character, then turned by yaw and pitch and moved closer by zoom.
struct ExperimentCamera {
  std::optional<Eigen::Vector3d> center;
  std::optional<double> distance, yaw, pitch, zoom;
  std::optional<bool> orthographic;
};

// "display": what the viewer draws.
struct ExperimentDisplay {
  std::optional<bool> skeleton, mesh, wireframe, flat, skeletonOnTop;  // "skeleton_on_top"
  std::optional<std::string> skeletonStyle;  // "skeleton_style": auto, thin, full, translucent
  std::optional<std::string> boneLabels;     // "bone_labels": auto, on, off
  // "view_skeletons": each view's own skeleton style (default, full, thin, translucent, none), in view order.
  std::optional<std::vector<std::string>> viewSkeletons;
  std::optional<std::string> gizmo;  // "gizmo": auto, on, off
};

// "slice": the viewer's slice plane across the selected bone (app/gui/slice_plane.h).
struct ExperimentSlice {
  std::optional<bool> on;
  std::optional<double> at;             // along the bone, 0 (head) .. 1 (tail)
  std::optional<Eigen::Vector2d> tilt;  // "tilt": [A, B] degrees, each in [-89, 89]
};

// "metrics": the viewer's metrics panel (app/gui/metrics_timeline.h).
struct ExperimentMetrics {
  std::optional<std::vector<std::string>>
      shown;                   // the metrics plotted: volume, rms, max, twist, self-intersections, area, edges
  std::optional<int> samples;  // samples of the timeline, 0 (the default) or 2 .. 10000
};

// One key of "clip.keys": the hand pose of the bones at a time (keyed_clip.h).
struct ExperimentKey {
  double time = 0;                            // seconds
  std::vector<ExperimentBoneRotation> bones;  // the bones it poses
  std::optional<Eigen::Vector3d> root;        // the world translation of the root (absent: zero)
};

// "clip": the viewer's keyed clip, played by the pose source "clip".
struct ExperimentClip {
  std::optional<std::vector<ExperimentKey>> keys;
};

// The evaluation's keys (evaluation::Plan).
struct ExperimentEvaluation {
  std::optional<std::vector<std::string>> poses;  // pose sets: animation, stress, examples, loo, reference
  std::optional<std::vector<int>> stressBones;    // "stress_bones"; empty: "all"
  std::optional<int> stressSteps;                 // "stress_steps", 2 .. 181
  std::optional<int> workers;                     // 0: every core
  std::optional<bool> selfIntersections;          // "self_intersections"
};

struct ExperimentFile {
  int version = kExperimentFileVersion;  // as read (1 or 2); always written as kExperimentFileVersion
  // "characters" (a list) or "character" (one): folders or importable files,
  // resolved against the file's folder when read. The viewer shows the first.
  std::vector<std::string> characters;
  std::optional<std::string> animation;  // clip of an imported file: "all", "together", an index or a name
  std::vector<MethodSet> methods;        // empty: the host's default methods
  // The top-level "handles" / "solver": the methods without their own take
  // these (already applied to `methods` when read); the host's default methods
  // use them too when `methods` is empty. Empty names: the workbench defaults.
  MethodSet defaults;
  ExperimentEvaluation evaluation;  // skinning evaluate only
  // The viewer's keys (skinning-viewer only).
  ExperimentColor color;
  std::optional<bool> overlay;  // view 2 drawn translucent over view 1
  ExperimentPose pose;
  std::optional<std::string> truth;          // an OBJ: the difference mode's ground truth
  std::optional<std::string> truthSequence;  // "truth_sequence": a folder of OBJ frames (the "sequence" reference)
  std::optional<std::string> obj;            // an OBJ shown instead of the deformed mesh
  ExperimentCamera camera;
  ExperimentDisplay display;
  ExperimentSlice slice;
  ExperimentMetrics metrics;
  ExperimentClip clip;
};

// Reads an experiment file (JSON, // comments allowed). Relative paths
// (characters, pose.pose_file, truth, obj) are resolved against the file's
// folder. Throws Error "file:line: \"key.path\": problem" for unreadable files,
// JSON syntax errors, unknown keys at any level, values of the wrong type or out
// of range.
ExperimentFile readExperimentFile(const std::filesystem::path& file);
// The same from text: `name` is used in messages and `folder` resolves
// relative paths.
ExperimentFile parseExperimentFile(const std::string& text, const std::string& name,
                                   const std::filesystem::path& folder);
// The file's text (version kExperimentFileVersion, the methods as "methods",
// only the keys that are set); parseExperimentFile reads it back to an equal
// struct. The caller writes it (atomically).
std::string experimentFileJson(const ExperimentFile& experiment);

// The evaluation's shorthand: one method per deformer with `base`'s handles and solver.
std::vector<MethodSet> methodsForDeformers(const MethodSet& base, const std::vector<MethodChoice>& deformers);

}  // namespace skinning
