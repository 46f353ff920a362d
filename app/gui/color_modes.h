#pragma once
// What the viewer's color modes show, computed for all views of one frame at
// once (so views share one range and stay comparable), with the legend and the
// numbers each view prints in its caption. Qt widgets are not involved: the
// window hands the result to its MeshViews.
//
//   shading     plain surface
//   handles     handle vertices colored by bone (legend: bone numbers)
//   handle      the selected bone's handle only
//   weights     w_k of the selected bone, 0..1
//   bones       bone colors blended by the weights (legend: bone numbers)
//   difference  per-vertex distance to the view's reference (ViewFrame:
//               by default view 1, or the ground truth); RMS / max in units
//               and in % of the rest diagonal
//   signed      signed deviation (V_i - R_i) . n_i from the view's reference R
//               along R's unit area-weighted vertex normals (metrics.h
//               signedDeviations): positive outward (red), negative inward
//               (blue), white at zero; range symmetric [-r, r], r the largest
//               |value| over all views (or fixed); legend in % of the rest
//               diagonal; readout: most inward / most outward
//   weight-difference      |w_A,k - w_B,k| for the selected bone k between the
//                          view's weights A and its reference view's B
//   weight-difference-all  1/2 sum_k |w_A,k - w_B,k| over all bones, in [0, 1]
//               (both: legend 0..1; refused in the readout when the
//               reference is not a view or the bone counts differ)
// Measures of error (difference, edges) use a ramp that is light at zero, the
// signed area change a blue-white-red one, weights and influences the course's
// dark-to-yellow ramp.
//   area        local area change against the rest shape (one-ring area ratio - 1)
//   edges       edge-length distortion max |l/l0 - 1| over a vertex's edges
//   influences  number of weights above 1e-6 per vertex
//   texture     the character's base-colour texture (Character::baseColorTexture) at its texture coordinates
//   checker     a UV checkerboard of ViewerSettings::checkerScale squares per UV unit
// texture and checker need texture coordinates; their colors are the shading mode's (the surface is sampled per
// pixel by MeshView, RenderOptions::surface), so the per-frame CPU work is the shading mode's.
// area and edges also print the volume ratio to rest (closed surfaces only),
// flagged "self-intersecting: N faces" when the deformed surface passes through
// itself (checked only when ColoringInput::checkSelfIntersections is set).
// The bars' labels carry their unit: % of the bounding-box diagonal
// (difference), % (area, edges), weights 0..1, influence counts.
#include <QString>
#include <QStringList>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "mesh_view.h"
#include "skinning/mesh.h"
#include "skinning/metrics.h"
#include "skinning/self_intersections.h"

namespace skinning::gui {

enum class ColorMode {
  Shading,
  Handles,
  Handle,
  Weights,
  Bones,
  Difference,
  Area,
  Edges,
  Influences,
  Signed,
  WeightDifference,
  WeightDifferenceAll,
  Texture,
  Checker
};
// Whether the mode compares each view with its reference (difference, signed,
// the weight differences).
bool comparesWithReference(ColorMode mode);

QStringList colorModeNames();  // in enum order: "shading", "handles", ...
std::optional<ColorMode> parseColorMode(const QString& name);
QString colorModeName(ColorMode mode);
// Tooltip text: what every mode shows.
QString colorModeHelp();

// The value range of the continuous modes. Automatic: [0, largest value over
// all views] ([-r, r] for the signed area change); fixed: as given, so two
// frames or two sessions can be compared.
struct ColorRange {
  bool fixed = false;
  double lo = 0, hi = 1;
};

// One view's data for a frame. Pointers may be null where the view has nothing
// (a failed deformer: V null; a solver not run yet: weights null).
//
// The view's reference (difference, signed, weight differences), first match:
//   referenceError set          the reference cannot be used (the readout says why)
//   referenceView >= 0          that view of the frame (its V; its weights for the weight differences)
//   reference set               those positions (rest, an example, a truth mesh or sequence frame)
//   ColoringInput::reference    the same, for every view without one of its own
//   otherwise                   view 1 (view 1 itself then shows zero)
struct ViewFrame {
  const Eigen::MatrixXd* V = nullptr;          // #V x 3 deformed positions
  const Eigen::VectorXi* handles = nullptr;    // #V bone indices or -1
  const Eigen::MatrixXd* weights = nullptr;    // #V x K
  int referenceView = -1;                      // index into ColoringInput::views, or -1
  const Eigen::MatrixXd* reference = nullptr;  // #V x 3
  QString referenceName;                       // for the readout ("rest", "view 2", ...)
  QString referenceError;
};

struct ViewColoring {
  Eigen::MatrixXd colors;  // #V x 3
  Legend legend;
  QString readout;          // one line for the caption (may be empty)
  double rms = 0, max = 0;  // difference mode: distance to the reference (mesh units)
  // The per-vertex values the colors show (#V; empty where the view has none,
  // and in the shading and bones modes), before the ramp: what the values
  // export writes. valueName names them (a PLY property: "distance",
  // "signed_deviation", ...), valueUnit their unit; referenceName is what the
  // view was compared with (empty for modes that compare nothing).
  Eigen::VectorXd values;
  QString valueName, valueUnit, referenceName;
  double mostInward = 0, mostOutward = 0;  // signed mode: the smallest and largest value (mesh units)
};

struct ColoringInput {
  ColorMode mode = ColorMode::Shading;
  const Mesh* rest = nullptr;  // rest shape (V, F)
  std::vector<ViewFrame> views;
  // What views without a reference of their own are compared with (ViewFrame); null: view 1.
  const Eigen::MatrixXd* reference = nullptr;
  QString referenceName = "view 1";
  int bone = 0;
  ColorRange range;
  // Whether rest->F is a closed surface (isClosedSurface), which decides if the
  // volume is reported; computed here when unset (hosts compute it once per mesh).
  std::optional<bool> closed;
  // For the edges mode: the rest edge lengths of rest->F, found once per mesh;
  // computed here when null.
  const EdgeDistortionMeter* edgeMeter = nullptr;
  // Whether the volume readouts test the deformed surfaces for self-intersections
  // (about 13 ms for the hand's 9,556 triangles: hosts set it for still frames, not during playback),
  // counting the faces that cross another one and did not at rest, as the
  // evaluation does. crossingMeter: the rest mesh's own crossings, found once per
  // mesh; computed here when null.
  bool checkSelfIntersections = false;
  const SelfIntersectionMeter* crossingMeter = nullptr;
};

// Colors every view. The resulting ranges are in each legend (lo, hi).
std::vector<ViewColoring> colorViews(const ColoringInput& input);

}  // namespace skinning::gui
