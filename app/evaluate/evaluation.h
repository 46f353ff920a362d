#pragma once
// The evaluation harness: a grid of methods over characters and pose sets,
// measured with the core's quality metrics. A host like the CLI: it drives
// Session and the plugins, and writes nothing itself (the CLI's `evaluate`
// command writes the report).
//
// Grid: characters x methods, each method a full pipeline (handle selector,
// weight solver, deformer: a MethodSet, as a view of the viewer). Weights are
// solved once per character and distinct (handles, solver), and shared by the
// methods that use them (the Workbench's cache). Each cell (character, method)
// is bound once and evaluated over all its poses.
//
// Pose sets:
//   animation  the character's reference frames (imported clips: 30 samples)
//   stress     per stressed bone: twist 0..180 degrees about the bone axis, then
//              bend 0..150 degrees, `stressSteps` poses each (core's stressPose)
//   examples   the example poses, with their shapes as ground truth
//   loo        leave-one-out, for deformers that learn from examples: bound
//              without example j, evaluated at example j against its shape
//   reference  characters that come with their own weights (glTF/FBX skins,
//              W.dmat): the animation, with the file's own linear blend
//              skinning as the ground truth (what the file's viewers show)
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skinning/workbench.h"

namespace skinning::evaluation {

struct Plan {
  std::vector<std::string> characters;  // folders or importable files
  // The grid's methods. Empty names are the workbench's defaults, resolved per
  // character (Workbench::resolve: no handles for a solver using the
  // character's weights). methodsForDeformers (skinning/experiment_file.h)
  // makes the list of one handle selector and solver with several deformers.
  std::vector<MethodSet> methods;
  std::vector<std::string> poseSets{"animation", "stress", "examples"};
  std::vector<int> stressBones;  // empty: every bone
  int stressSteps = 7;           // poses per sweep (twist and bend each)
  int workers = 0;               // threads evaluating cells at once; 0: every core
  // When set, each finished cell's rows are saved there (one file per cell,
  // written atomically, named by a hash of everything that determines the cell:
  // the bytes of the character's files, the plugin API version, the methods),
  // and a cell whose file exists is read back instead of evaluated: a killed run
  // resumes where it stopped. The caller removes the folder when it is done.
  std::filesystem::path cacheDir;
  // Count self-intersecting triangles per pose (CGAL; about 13 ms per pose on
  // 10k triangles). On by default: the volume of a surface that passes through
  // itself is not its volume, so a pose that self-intersects is flagged.
  bool selfIntersections = true;
};

// One evaluated pose of one cell. NaN where a metric does not apply.
struct Row {
  std::string character, handles, solver, deformer, poseSet, pose;
  int vertices = 0, faces = 0;  // the character's mesh
  int bone = -1;                // stressed bone, else -1
  double twistDegrees = 0, bendDegrees = 0;
  double rmsPercent = NAN, maxPercent = NAN;                   // distance to the ground truth, % of the rest diagonal
  double normalDeviationMean = NAN, normalDeviationMax = NAN;  // angle to the ground truth's vertex normals, degrees
  double volumeRatio = NAN;                                    // closed meshes only
  double areaChangeP95 = NAN, areaChangeMax = NAN;             // |one-ring area ratio - 1|
  double edgeDistortionMean = NAN, edgeDistortionP95 = NAN, edgeDistortionMax = NAN;
  double twistCollapse = NAN;      // twist poses: smallest cross-section at the joint / rest (1 = none, 0 = collapsed)
  double stitchingResidual = NAN;  // deformers that stitch per-face transforms: their relative residual
  // Triangles crossing another one that do not at rest (SelfIntersectionMeter:
  // the rest mesh's own crossings are not counted); NaN unless
  // Plan::selfIntersections.
  double selfIntersectingFaces = NAN;
  double deformMs = NAN, bindMs = NAN;
};

// Twist collapse (Row::twistCollapse): core's twistCollapse (skinning/metrics.h).

// Runs the plan: characters and their weights one after the other, then the
// cells on `workers` threads (each cell on one thread, into its own slot, so the
// rows come in grid order whatever the number of workers, and results.csv is
// bit-identical for 1 and N workers). progress(message) is called once per cell
// with the count and an ETA (may be empty; called from the workers, one at a
// time). Throws Error for unknown plugins, pose sets or bones before any work,
// and the first failing cell's error (in grid order) after the others finished.
std::vector<Row> run(const Registry& registry, const Plan& plan,
                     const std::function<void(const std::string&)>& progress = {});

// The grid's cells in order, for running them elsewhere (one task per cell on a
// cluster: `docs/examples/python/evaluate_on_dask.py`). Loads the characters to
// leave out the cells that would be skipped (a deformer that needs examples on
// a character without any).
struct CellId {
  int character = 0, method = 0;  // indices into plan.characters / plan.methods
  std::string description;        // "hand / lbs" (methodLabels)
};
// The label of each of plan.methods in progress messages and cell
// descriptions: the deformer ("lbs(max-influences=2)") when every method has
// the same handles and solver, else also those ("lbs with cylinder handles,
// bbw weights"; "default" for an empty name).
std::vector<std::string> methodLabels(const std::vector<MethodSet>& methods);
std::vector<CellId> cells(const Registry& registry, const Plan& plan);
// One cell: prepares its character (handles, weights) and evaluates the cell.
// The rows equal those run() gives for this cell, so concatenating the cells'
// rows in the order of cells() gives run()'s results.csv.
std::vector<Row> runCell(const Registry& registry, const Plan& plan, const CellId& cell);

// The rows as CSV (header line, one line per row, NaN as empty fields, numbers
// with 9 significant digits) and JSON (an array of objects, NaN as null). The
// CSV holds what does not depend on the machine; timingsCsv the same keys with
// deform_ms and bind_ms (the JSON has both).
std::string toCsv(const std::vector<Row>& rows);
std::string timingsCsv(const std::vector<Row>& rows);
std::string toJson(const std::vector<Row>& rows);
// Per cell and pose set: poses, mean and max of each metric, as a Markdown table.
// The method column is the deformer, with the handles and solver when the rows'
// methods differ in them.
// The smallest volume ratio is marked "(self-intersecting)" when its pose
// passes through itself, and a column counts such poses.
std::string summaryTable(const std::vector<Row>& rows);

}  // namespace skinning::evaluation
