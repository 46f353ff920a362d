#pragma once
// Export of the per-vertex values behind the current color mode (ViewColoring::values),
// for every view of one frame, exactly as the colors show them (before the ramp).
//
//   FILE.csv  one table: "vertex" then one column per view, named
//             "view I: METHODS vs REFERENCE (UNIT)"; comment lines give the mode
//   FILE.ply  one PLY per view (core io/ply.h): FILE_view1.ply, FILE_view2.ply, ...
//             beside FILE's name, each with that view's deformed positions, the
//             rest triangles and one vertex property named after the mode
//             (e.g. "property double signed_deviation"); written into a stage and
//             renamed together (OutputFolder), so they appear at once and earlier
//             FILE_view*.ply files are replaced
// Views without values (no result, a refused reference) are left out; no view
// with values, or a mode without values (shading, bones), is an Error.
#include <QString>
#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "color_modes.h"

namespace skinning::gui {

struct ViewValues {
  QString label;                           // "view 1: lbs (handles: file, weights: harmonic)"
  const ViewColoring* coloring = nullptr;  // values, their name, unit and reference
  const Eigen::MatrixXd* V = nullptr;      // #V x 3 positions shown (the deformed mesh)
};

// Throws Error for an extension other than .csv / .ply or an unwritable path
// (before anything is written).
void checkValuesPath(const std::filesystem::path& path);
// Writes the values; returns the files written. F: #F x 3 triangles of the mesh.
std::vector<std::filesystem::path> writeViewValues(const std::filesystem::path& path, ColorMode mode,
                                                   const std::vector<ViewValues>& views, const Eigen::MatrixXi& F);
// The PLY file of view i (0-based) for `path` (FILE.ply -> FILE_view<i+1>.ply).
std::filesystem::path plyPathOfView(const std::filesystem::path& path, int view);

}  // namespace skinning::gui
