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
//   difference  per-vertex distance to the reference (view 1 or the ground
//               truth); RMS / max in units and in % of the rest diagonal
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
  Texture,
  Checker
};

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
struct ViewFrame {
  const Eigen::MatrixXd* V = nullptr;        // #V x 3 deformed positions
  const Eigen::VectorXi* handles = nullptr;  // #V bone indices or -1
  const Eigen::MatrixXd* weights = nullptr;  // #V x K
};

struct ViewColoring {
  Eigen::MatrixXd colors;  // #V x 3
  Legend legend;
  QString readout;          // one line for the caption (may be empty)
  double rms = 0, max = 0;  // difference mode: distance to the reference (mesh units)
};

struct ColoringInput {
  ColorMode mode = ColorMode::Shading;
  const Mesh* rest = nullptr;  // rest shape (V, F)
  std::vector<ViewFrame> views;
  const Eigen::MatrixXd* reference = nullptr;  // difference: what views are compared with; null: view 1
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
